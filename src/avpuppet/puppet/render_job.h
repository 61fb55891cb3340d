// The avatar video: a parameter track -> face states (avatar/face_mapping.h: the closed-rest
// rule) -> the posed avatar (built-in or glTF, avatar_rig.h) -> rendered frames -> H.264 MP4,
// with the source's audio muxed in. Rendering and encoding run on their own threads, so with the
// caller's producer (decode and tracking) the job keeps both cores busy.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/avatar/controls.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/puppet/avatar_rig.h"
#include "avpuppet/puppet/avatar_scene.h"
#include "avpuppet/puppet/framing.h"

namespace avp::puppet {

struct RenderJobOptions {
  int width = 720;
  int height = 576;
  SceneOptions scene;
  std::string backend = "auto";  // renderer backend: auto, egl, osmesa
  // Antialiasing: multisampling (0, 2, 4, 8 samples), or with none FXAA on the rendered image
  // (render/fxaa.h), which on llvmpipe costs a fraction of 4x MSAA's doubling of the render
  // time (docs/measurements.md).
  int msaa = 0;
  bool fxaa = true;  // with msaa 0
  double fps = 0.0;  // 0: from the track's timestamps
  // The whole sound against the picture: positive, the sound comes later (the picture leads);
  // negative, earlier. Silence fills where there is no sound.
  double audio_offset_s = 0.0;
  AvatarChoice avatar;  // default: the built-in head
  avatar::FaceMapping mapping;
  avatar::Manipulations manipulations;
  // The inner-lip aperture the closed-rest rule calibrates (avatar::LipAperture): unset, from
  // the track itself (RenderAvatarVideo) or the generic one (RenderAvatarStream); the speaker
  // model's (LipAperture::FromModel) where there is one.
  std::optional<avatar::LipAperture> aperture;
  // Frame the avatar like the speaker (framing.h): the picture the size of `source` (even sides),
  // the avatar's outer eye corners where the speaker's are on average in the track. Front view,
  // glTF avatars with landmarks and the built-in head; RenderAvatarVideo only (it needs the
  // track); width and height are then ignored.
  bool frame_like_speaker = false;
  // The avatar's identity modes fitted to the speaker's face (puppet::WithLikeness) from the
  // track's closed rest: RenderAvatarVideo only (it needs the track); glTF avatars with identity
  // modes (the ICT face).
  bool likeness = false;
  // The speaker's video: with side_by_side, each output frame is speaker | avatar (frame i of
  // the source beside row i of the track, so the track must come from this source).
  std::filesystem::path source;
  bool side_by_side = false;
  // Where the sound comes from (usually `source`); empty: a silent video.
  std::filesystem::path audio;
  std::function<void(int done, int total)> progress;
  std::function<bool()> cancelled;  // polled per frame
  // Given, called with each frame's record and the face state the avatar is posed with, in
  // frame order, before that frame is rendered (on the render thread in RenderAvatarStream):
  // puppet's --arkit-csv. RenderAvatarVideo and RenderAvatarStream only.
  std::function<void(const articulatory::ParamsRecord&, const FaceState&)> face_state;
};

struct RenderJobResult {
  int frames = 0;
  double fps = 0.0;
  bool audio = false;           // muxed
  std::string audio_notice;     // why not, when not; or that the sound was padded to the video
  std::string backend;          // renderer backend and GL renderer
  double seconds = 0.0;         // wall time of the whole job
  double render_seconds = 0.0;  // posing + rendering only (render thread busy time)
  double encode_seconds = 0.0;  // handing frames to the encoder (encode thread busy time)
  std::string likeness;         // with options.likeness: one line on what was fitted
};

// Throws std::runtime_error (one line) on an unwritable output, a renderer that cannot start,
// a track without any face, or a failed mux; nothing is left under `output` then.
RenderJobResult RenderAvatarVideo(const std::vector<articulatory::ParamsRecord>& track,
                                  const std::filesystem::path& output,
                                  const RenderJobOptions& options);

// The same from face states made already (one per frame at options.fps, which must be set;
// the sound starts at `first_timestamp_s` of options.audio). options.mapping, manipulations,
// aperture and frame_like_speaker are not used: `framing`, where given, frames the avatar.
RenderJobResult RenderFaceStates(const std::vector<FaceState>& states, double first_timestamp_s,
                                 const std::filesystem::path& output,
                                 const RenderJobOptions& options,
                                 const std::optional<SpeakerFraming>& framing = std::nullopt);

// The streaming form, for a track still being made: `produce` runs on its own thread and calls
// `emit` for each frame in order (with the decoded frame when options.side_by_side, to show the
// speaker without decoding twice); emit returns false once the job is abandoned. Decode,
// tracking, rendering and encoding then all run at once. Head translation is relative to the
// first face (see avatar::FaceStateStream). `fps` is the input's frame rate.
struct StreamItem {
  articulatory::ParamsRecord record;
  Image frame;  // empty unless side by side
};
using ParamsProducer = std::function<void(const std::function<bool(StreamItem)>& emit)>;
RenderJobResult RenderAvatarStream(const ParamsProducer& produce, double fps,
                                   const std::filesystem::path& output,
                                   const RenderJobOptions& options);

// speaker | avatar: the speaker's frame (BGR) scaled to the avatar's height, beside it; widths
// kept even for H.264.
Image SideBySide(const Image& speaker, const Image& avatar);
// The width SideBySide gives a speaker's frame of that size beside an avatar `height` high.
int SpeakerWidthBeside(int speaker_width, int speaker_height, int height);

// The frame rate a track was sampled at: the median timestamp step.
double TrackFps(const std::vector<articulatory::ParamsRecord>& track);

}  // namespace avp::puppet

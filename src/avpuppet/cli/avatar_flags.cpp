#include "avpuppet/cli/avatar_flags.h"

#include <cstdio>
#include <stdexcept>
#include <tuple>

#include "avpuppet/avatar/controls.h"
#include "avpuppet/avatar/face_mapping.h"

namespace avp::cli {

void AvatarFlags::Add(CLI::App& c) {
  c.add_option("--view", view, "front, side, or xray (side view, translucent skin: the tongue)")
      ->capture_default_str();
  size_option =
      c.add_option("--size", size, "Avatar image size WIDTHxHEIGHT")->capture_default_str();
  c.add_flag("--frame-like-speaker", frame_like_speaker,
             "Frame the avatar like the speaker's video: its size, the eyes where the "
             "speaker's are on average (front view; not with --size)");
  c.add_option("--background", background, "Background colour R,G,B in 0..255");
  AddAudioOffset(c, &audio_offset);
  AddDriving(c);
}

void AvatarFlags::AddDriving(CLI::App& c) {
  AddAvatarChoice(c, &avatar, &plain_face);
  c.add_flag("--likeness", likeness,
             "Give the avatar the speaker's face proportions: its identity modes fitted to the "
             "speaker's landmarks at rest (the ICT face: ict-face-identity.glb beside it)");
  c.add_option("--mapping", mapping,
               "Mapping JSON whose face_state section maps the parameters to the face state "
               "(see README)");
  c.add_option("--gain", gains, "Override a face-state gain, e.g. --gain jaw_open=0.15");
  manipulations.Add(c);
  c.add_option("--backend", backend, "Renderer: auto (EGL, then OSMesa), egl, osmesa")
      ->capture_default_str();
  c.add_option("--msaa", msaa,
               "Antialiasing by multisampling: 0 (FXAA on the rendered image instead, about half "
               "the render time on a CPU), 2, 4 or 8 samples")
      ->check(CLI::IsMember({0, 2, 4, 8}))
      ->capture_default_str();
  c.add_flag("-q,--quiet", quiet, "No progress or summary on stderr");
}

void ManipulationFlags::Add(CLI::App& c) {
  c.add_option("--delay", delays,
               "Delay a channel against the sound, with its unit: --delay jaw1=80ms (the avatar "
               "later), --delay lips2=-0.08s (earlier: the picture leads); channels: jaw1, lips1, "
               "lips2, lips3, eyebrow, eyelids, tongue, head_rotation");
  c.add_option("--scale", scales,
               "Scale a channel about its mean, e.g. --scale lips2=0.5, --scale head_rotation=0");
  c.add_option("--freeze", freezes,
               "Hold a channel at its mean, e.g. --freeze lips1, --freeze eyelids");
}

avatar::Manipulations ManipulationFlags::ToManipulations() const {
  avatar::Manipulations m;
  for (const std::string& d : delays) avatar::AddDelay(m, d);
  for (const std::string& s : scales) avatar::AddScale(m, s);
  for (const std::string& f : freezes) avatar::AddFreeze(m, f);
  return m;
}

void AddAudioOffset(CLI::App& c, std::string* offset) {
  c.add_option("--audio-offset", *offset,
               "Shift the whole sound against the picture, with its unit: 40ms (the sound later: "
               "the picture leads), -0.04s (earlier); silence fills the gap");
}

double AudioOffsetSeconds(const std::string& offset) {
  return offset.empty() ? 0.0 : avatar::ParseDuration(offset, "--audio-offset") / 1000.0;
}

std::string DescribeManipulations(const avatar::Manipulations& manipulations,
                                  double audio_offset_s) {
  std::string text = manipulations.Describe();
  if (audio_offset_s == 0.0) return text;
  char offset[96];
  std::snprintf(offset, sizeof offset, "the whole sound %+.0f ms (%s the picture)",
                1000.0 * audio_offset_s, audio_offset_s > 0 ? "after" : "before");
  return text == "none" ? offset : text + ", " + offset;
}

std::pair<int, int> ParseFrameSize(const std::string& size, const std::string& flag) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(size.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 16 ||
      h < 16 || w > 8192 || h > 8192 || w % 2 || h % 2)
    throw std::invalid_argument(flag + " must be WIDTHxHEIGHT with even sides, e.g. 720x576, not " +
                                size);
  return {w, h};
}

puppet::RenderJobOptions AvatarFlags::ToOptions() const {
  puppet::RenderJobOptions o;
  char rest = 0;
  std::tie(o.width, o.height) = ParseFrameSize(size);
  o.scene.view = puppet::ParseView(view);
  if (!background.empty()) {
    int r = 0, g = 0, b = 0;
    if (std::sscanf(background.c_str(), "%d,%d,%d%c", &r, &g, &b, &rest) != 3 || r < 0 || g < 0 ||
        b < 0 || r > 255 || g > 255 || b > 255)
      throw std::invalid_argument("--background must be R,G,B in 0..255, not " + background);
    o.scene.background = {render::LinearFromSrgb(r / 255.0f), render::LinearFromSrgb(g / 255.0f),
                          render::LinearFromSrgb(b / 255.0f)};
  }
  if (!mapping.empty()) o.mapping = avatar::LoadFaceMapping(mapping);
  for (const std::string& g : gains) avatar::ApplyGainOverride(o.mapping, g);
  o.manipulations = manipulations.ToManipulations();
  o.backend = backend;
  o.msaa = msaa;
  o.side_by_side = side_by_side;
  o.frame_like_speaker = frame_like_speaker;
  o.audio_offset_s = AudioOffsetSeconds(audio_offset);
  o.likeness = likeness;
  if (frame_like_speaker && o.scene.view != puppet::View::kFront)
    throw std::invalid_argument("--frame-like-speaker needs --view front");
  if (frame_like_speaker && size_option && size_option->count() > 0)
    throw std::invalid_argument(
        "--frame-like-speaker takes the speaker video's size: not with --size");
  o.fps = fps;
  // Last: loading an avatar takes a moment, the checks above none. Its notice is printed with
  // the job's (AvatarNotice), so that an error stays the only line.
  o.avatar = ChooseAvatar(avatar, plain_face);
  return o;
}

void AddAvatarChoice(CLI::App& c, std::string* avatar, bool* plain_face) {
  c.add_option("--avatar", *avatar,
               "builtin, ict, or a glTF / GLB / VRM file (default: the ICT face of the data "
               "folder, else the built-in head)");
  c.add_flag("--plain-face", *plain_face,
             "Leave a glTF face in its own skin colour: no lips and brows painted from its "
             "landmarks (they are painted only on a face without colours or a texture of its own)");
}

puppet::AvatarChoice ChooseAvatar(const std::string& avatar, bool plain_face) {
  avatar::GltfAvatarOptions gltf;
  gltf.paint_face = !plain_face;
  return puppet::ChooseAvatar(avatar, gltf);
}

void AvatarNotice(const puppet::RenderJobOptions& options) {
  if (!options.avatar.notice.empty())
    std::fprintf(stderr, "avpuppet: notice: %s\n", options.avatar.notice.c_str());
}

}  // namespace avp::cli

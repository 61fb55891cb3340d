// From a speaker's parameters (params.csv rows, SD units of the speaker's model) to the
// avatar's controls, and the manipulations researchers make on the way (delay, freeze, scale).
//
// Each control is clamp(offset + gain * parameter, min, max). The defaults make the speaker's
// mean (all parameters 0) a slightly open, relaxed mouth and +-3 SD the range of clear speech;
// a JSON file overrides any of them, `--gain jaw1=1.2` style flags override the gains.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/avatar/head.h"

namespace avp::avatar {

struct ChannelMap {
  double gain = 1.0;
  double offset = 0.0;
  double min = -1e9;
  double max = 1e9;
  double Apply(double value) const;
};

struct AvatarMapping {
  static constexpr int kFormatVersion = 1;
  ChannelMap jaw1{4.5, 5.0, 0.0, 28.0};     // -> jaw rotation, degrees
  ChannelMap lips1{0.35, 0.0, -1.0, 1.2};   // -> lip rounding
  ChannelMap lips2{0.30, 0.25, 0.0, 1.0};   // -> lip closing
  ChannelMap lips3{1.2, 0.0, -3.0, 5.0};    // -> upper lip raise, mm
  ChannelMap eyebrow{2.0, 0.0, -4.0, 8.0};  // -> brow raise, mm
  double head_rotation = 1.0;               // gain on pose_Rx, pose_Ry, pose_Rz
  double head_translation = 1.0;            // gain on the head's movement about its mean, mm

  ChannelMap* Find(const std::string& parameter);
};

// The speaker parameters (jaw1, lips1, lips2, lips3, eyebrow) that pose the avatar at rest
// with its mouth closed under `mapping`: the jaw at its smallest rotation, the lips fully
// closing, no rounding, the upper lip and the brows where the mapping puts 0. A speaker's own
// "closed" frame is not that: the parameters are relative to the speaker's mean face in speech.
// For still rest images (the stimuli's AAO: "resting position, closed mouth").
articulatory::Parameters ClosedRestParameters(const AvatarMapping& mapping);

// The mapping file: {"format": "avpuppet-avatar-mapping", "version": 1,
//   "jaw1": {"gain": .., "offset": .., "min": .., "max": ..}, ..., "head_rotation": ..,
//   "head_translation": .., "face_state": {...}}. Absent fields keep their defaults; the
// "face_state" section (the FaceState mapping, face_mapping.h: LoadFaceMapping) is skipped here.
// Throws std::runtime_error naming the file and field on bad input.
AvatarMapping LoadMapping(const std::filesystem::path& path);
std::string MappingToJson(const AvatarMapping& mapping);

// "NAME=VALUE" (VALUE optionally followed by `unit`, "80ms") -> {NAME, VALUE}. Throws
// std::invalid_argument naming `flag` when there is no '=' or VALUE is not a finite number.
std::pair<std::string, double> SplitAssignment(const std::string& text, const std::string& flag,
                                               std::string_view unit);

// "jaw1=1.2" -> gain of jaw1. Throws std::invalid_argument naming the flag.
void ApplyGainOverride(AvatarMapping& mapping, const std::string& assignment);

// Manipulations of the measured tracks, applied before the mapping, by channel: the five
// articulatory parameters (jaw1, lips1, lips2, lips3, eyebrow), and "eyelids" (both lids),
// "tongue" (TB, TD, TTV, TTH; JH is the jaw's) and "head_rotation" (pitch, yaw, roll).
struct Manipulations {
  // channel -> delay: positive, the avatar moves later than the sound; negative, earlier (the
  // picture leads the sound), which needs the whole track (NeedsWholeTrack).
  std::map<std::string, double> delay_ms;
  // channel -> factor on its deviation from the mean (the parameters' mean is the speaker
  // model's, 0; the other channels' the track's).
  std::map<std::string, double> scale;
  std::vector<std::string> freeze;  // channels held at that mean
  // Negative delays look ahead, and the eyelids, tongue and head rotation are manipulated on
  // the whole track only (Manipulate), not one frame at a time (ParameterManipulator).
  bool NeedsWholeTrack() const;
  // "jaw1 +80 ms, eyelids frozen, ..." for a command to echo; "none" without any.
  std::string Describe() const;
};
// "jaw1=80ms", "jaw1=-0.08s" (delay; the unit is required), "lips2=0.5" (scale), "lips1"
// (freeze). Throws std::invalid_argument naming the flag and the valid channel names.
void AddDelay(Manipulations& m, const std::string& assignment);
// "80ms", "-0.08s" -> milliseconds. Throws std::invalid_argument naming `flag` for a value
// without its unit or not a finite number.
double ParseDuration(const std::string& value, const std::string& flag);
void AddScale(Manipulations& m, const std::string& assignment);
void AddFreeze(Manipulations& m, const std::string& parameter);

// Applies the parameters' manipulations to a whole track (frames in order). Frames without a
// face keep no parameters; a delayed parameter at a time before the track starts takes the first
// face's value, after it ends the last face's. (The eyelids, tongue and head rotation are
// manipulated on the face states: face_mapping.h's FaceStatesForTrack.)
void Manipulate(std::vector<articulatory::ParamsRecord>& track, const Manipulations& m);

namespace internal {
// One channel's series (values at `times`, frames with a face marked in `faces`) manipulated as
// `m` says for `channel`: delayed, then scaled or frozen about 0 (`about_zero`) or the series'
// mean.
void ManipulateSeries(const std::vector<double>& times, const std::vector<bool>& faces,
                      std::vector<double>& values, const Manipulations& m,
                      const std::string& channel, bool about_zero);
}  // namespace internal

// The same manipulations one frame at a time (frames in order, faces only): a delay looks back
// into the frames already seen.
class ParameterManipulator {
 public:
  // Throws std::invalid_argument (one line) for manipulations that need the whole track.
  explicit ParameterManipulator(const Manipulations& manipulations);
  articulatory::Parameters Next(double timestamp_s, const articulatory::Parameters& parameters);

 private:
  Manipulations manipulations_;
  std::vector<std::vector<std::pair<double, double>>> history_;  // per parameter: (t, value)
};

// The head's mean position over a track's faces (pose_T*, mm); zeros without a face.
articulatory::HeadPose MeanHeadPosition(const std::vector<articulatory::ParamsRecord>& track);
// Head motion of `pose` about `reference`'s position (rotations are absolute, as measured).
HeadMotion HeadMotionAbout(const articulatory::HeadPose& pose,
                           const articulatory::HeadPose& reference, double rotation_gain,
                           double translation_gain);

// Per-frame controls for a whole track. Frames without a face hold the last face's controls (the
// avatar does not vanish); before the first face, the rest pose. Head translation is relative
// to the track's mean head position.
std::vector<AvatarControls> ControlsForTrack(const std::vector<articulatory::ParamsRecord>& track,
                                             const AvatarMapping& mapping);

// The same, one frame at a time, for a track that is still being tracked: the delay looks back
// into the frames already seen, and head translation is relative to the first face's position
// (the mean is not known yet).
class ControlStream {
 public:
  ControlStream(const AvatarMapping& mapping, const Manipulations& manipulations);
  AvatarControls Next(const articulatory::ParamsRecord& record);

 private:
  AvatarMapping mapping_;
  ParameterManipulator manipulator_;
  bool have_reference_ = false;
  articulatory::HeadPose reference_;
  AvatarControls last_;
};

}  // namespace avp::avatar

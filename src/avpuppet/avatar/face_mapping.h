// From a speaker's parameters (params.csv rows: jaw1, lips1-3, eyebrow in SD units of the
// speaker's model, eyelids, tongue, head pose) to the avatar-independent FaceState (52 ARKit
// weights, head motion, tongue) that every avatar is driven with. The manipulations
// (controls.h: delay, freeze, scale) act on the parameters before this mapping, as for
// AvatarControls.
//
// The closed-rest rule. A speaker's parameters are relative to their mean face in speech, so 0
// is a half-open mouth; mapped with fixed offsets, a silence with shut lips shows teeth and a
// /b p m/ closure stops short. Instead the lips are mapped through the inner-lip aperture, a
// the tracked inner-lip opening moved by the manipulations through the model's gradient
// (LipAperture::OfRecord), calibrated on the speaker's own frames:
//   closed = the aperture's `closed_quantile` (5th percentile) over the track's faces,
//   open   = its `open_quantile` (95th percentile),
//   apart  = clamp(((a - closed) / (open - closed) - dead_zone) / (1 - dead_zone), 0, 1),
//   jawOpen = clamp(jaw_open.gain * (jaw1 - jaw1 at its closed_quantile)),
//   mouthClose = jawOpen * (1 - apart)   (ARKit: the lips meet when mouthClose == jawOpen).
// So every frame whose aperture lies within `dead_zone` (a fifth) of the range above the speaker's
// closed level shows lips that meet, whatever the jaw does. A frame whose pixels show the lips
// shut (ParamsRecord::mouth_interior at most `shut_interior`) counts as at the closed level where
// its tracked aperture is within `shut_reach` of the range (see LipsApart). Streaming, the levels
// start from the prior (closed = aperture 0, the inner lip points touching; open = the model mean
// + 1.64 of its SD) and are re-estimated from the frames so far every `recalibrate_every` frames
// once `min_calibration_frames` faces have been seen. Eyelids, without an appearance model
// (EyelidSource::kLandmarks): per eye the upper lid's closure c = 1 - u / median u, u its height
// above the line through the eye's corners (appearance::LidHeights), and
//   eyeBlink = clamp((c - blink_open) / (full - blink_open), 0, 1),
// `full` = 0.9 x the median peak of the track's blinks (runs with c > blink_detect), within
// [blink_full_min, blink_full_max], else blink_full (dlib's lid points stop short of the corner
// line on a shut eye: a full blink reads c ~ 0.8). The upper lid, not the eye aspect ratio: a
// smile's cheeks push the lower lid up, which the aspect ratio reads as a third of a blink (d18:
// the avatar's eyes shut in every broad smile). The lower lid's closure l = 1 - h / median h
// gives eyeSquint = clamp((l - squint_open) / (squint_full - squint_open), 0, 1), and c above
// is the upper lid's closure less blink_squint_share x l (the cheeks lower the upper lid a
// little too).
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/avatar/controls.h"
#include "avpuppet/avatar/landmark_retarget.h"
#include "avpuppet/core/face_state.h"

namespace avp::avatar {

// The blendshapes MapFaceState sets (the others stay 0): what an avatar must have targets for to
// show the speaker.
inline constexpr std::array<Blendshape, 19> kMappedBlendshapes = {Blendshape::kJawOpen,
                                                                  Blendshape::kMouthClose,
                                                                  Blendshape::kMouthFunnel,
                                                                  Blendshape::kMouthPucker,
                                                                  Blendshape::kMouthStretchLeft,
                                                                  Blendshape::kMouthStretchRight,
                                                                  Blendshape::kMouthUpperUpLeft,
                                                                  Blendshape::kMouthUpperUpRight,
                                                                  Blendshape::kMouthLowerDownLeft,
                                                                  Blendshape::kMouthLowerDownRight,
                                                                  Blendshape::kMouthRollUpper,
                                                                  Blendshape::kMouthRollLower,
                                                                  Blendshape::kBrowInnerUp,
                                                                  Blendshape::kBrowOuterUpLeft,
                                                                  Blendshape::kBrowOuterUpRight,
                                                                  Blendshape::kBrowDownLeft,
                                                                  Blendshape::kBrowDownRight,
                                                                  Blendshape::kEyeBlinkLeft,
                                                                  Blendshape::kEyeBlinkRight};

// The head-frame inner-lip opening (articulatory::InnerLipOpening: % of the outer eye corner
// distance) as a linear function of the parameters: at_mean + gradient . p.
struct LipAperture {
  double at_mean = 0.0;
  articulatory::Parameters gradient{};
  double Of(const articulatory::Parameters& p) const;
  // The frame's tracked opening moved by what the manipulations changed, Of(p) -
  // Of(record.parameters), where the record has landmarks (`record` unmanipulated, `p` its
  // manipulated parameters); Of(p) where it has none. Without manipulations it is the tracked
  // opening itself: the model's gradient alone misses closures the tracker sees (its head
  // rotation terms move the opening too, and a short clip's model is rough).
  double OfRecord(const articulatory::ParamsRecord& record,
                  const articulatory::Parameters& p) const;
  // Its spread over frames whose parameters are independent with unit SD: |gradient|.
  double Spread() const;

  static LipAperture FromModel(const articulatory::ArticulatoryModel& model);
  // Least squares of the observed inner-lip opening on the parameters over the track's faces with
  // landmarks; nullopt with fewer than 20 such frames.
  static std::optional<LipAperture> FromTrack(const std::vector<articulatory::ParamsRecord>& track);
  // Without a model or landmarks: jaw1 opens, lips2 closes (the signs every model has).
  static LipAperture Generic();
};

// Where the eyeBlink weights come from.
enum class EyelidSource {
  kLandmarks,  // the EAR rule above where the record has landmarks, else the record's eyelid
  kRecord,     // the record's eyelid columns as they are (an appearance model measured them)
};

// Each weight is ChannelMap::Apply(parameter) clamped to 0..1 (min/max narrow it further).
struct FaceMapping {
  static constexpr int kFormatVersion = 1;
  ChannelMap jaw_open{0.12, 0.0, 0.0, 1.0};       // on jaw1 above its closed level
  ChannelMap pucker{0.25, 0.0, 0.0, 1.0};         // lips1 -> mouthPucker
  ChannelMap funnel{0.15, 0.0, 0.0, 1.0};         // lips1 -> mouthFunnel
  ChannelMap stretch{-0.20, 0.0, 0.0, 1.0};       // lips1 -> mouthStretchLeft/Right
  ChannelMap upper_up{0.20, 0.0, 0.0, 1.0};       // lips3 -> mouthUpperUpLeft/Right, times apart
  ChannelMap roll_upper{-0.10, 0.0, 0.0, 1.0};    // lips3 -> mouthRollUpper
  ChannelMap lower_down{-0.15, 0.0, 0.0, 1.0};    // lips2 -> mouthLowerDownLeft/Right, times apart
  ChannelMap roll_lower{0.0, 0.0, 0.0, 1.0};      // lips2 -> mouthRollLower, times (1 - apart)
  ChannelMap brow_inner_up{0.25, 0.0, 0.0, 1.0};  // eyebrow -> browInnerUp
  ChannelMap brow_outer_up{0.20, 0.0, 0.0, 1.0};  // eyebrow -> browOuterUpLeft/Right
  ChannelMap brow_down{-0.25, 0.0, 0.0, 1.0};     // eyebrow -> browDownLeft/Right
  double head_rotation = 1.0;                     // gain on pose_Rx, pose_Ry, pose_Rz
  double head_translation = 1.0;                  // gain on the head's movement about its mean, mm

  // The closed-rest rule (see the top of this file).
  double closed_quantile = 0.05;
  double open_quantile = 0.95;
  double dead_zone = 0.20;  // fraction of the closed..open range that still shows closed lips
  int min_calibration_frames = 50;
  int recalibrate_every = 25;
  // With an avatar that has landmarks (LandmarkRetarget): its mouth, jaw and brow
  // blendshapes from the speaker's landmarks (landmark_retarget.h) instead of the gains above.
  bool landmark_retarget = true;
  // Its dead zone (as dead_zone for the gains): the frames whose aperture lies within this
  // fraction of the range above the closed level show inner lips that meet (the speaker's
  // inner-lip gap taken out of the landmarks solved for, and mouthClose = jawOpen after the
  // solve, which alone left the lips a sliver apart over the jaw it found). Narrower than the
  // gains' because the landmarks follow the lips' own shape. On the 60 GRID s1 clips
  // (eval-transfer): 0.10 closed the avatar's lips at 93 % of the speaker's b/p/m closures with
  // false closures in 24 % of the other words, 0.15 98 % and 29 %, 0.20 98 % and 34 %.
  double retarget_dead_zone = 0.15;
  // A frame whose pixels show no more of the mouth's inside than this (ParamsRecord::
  // mouth_interior, pixels per column between the inner lips) has shut lips: its aperture is
  // taken as the closed level (plus what the manipulations changed). The tracked inner-lip points
  // stay apart on a pressed /b/ (bbaf2n's "bin": as far apart as in its open vowels) where the
  // pixels between them are lip.
  double shut_interior = 0.05;
  // ... where the tracked opening is at most this far up the closed..open range: a tongue tip
  // between parted lips is as pink as they are.
  double shut_reach = 0.40;
  // Blinks from the upper lid's closure c = 1 - height / median height (appearance::LidHeights),
  // squints from the lower lid's.
  EyelidSource eyelids = EyelidSource::kLandmarks;
  double blink_open = 0.10;  // c at or below: eyeBlink 0
  // A smile's cheeks lower the upper lid too (d18's broad smile: c up to 0.27 with l 0.4-0.6):
  // c less this share of the lower lid's closure l. 0.5 kept every smile frame open but cost
  // 0.03 of lids r on GRID s1 (eval-transfer, 0.922 against 0.951 at 0); 0.25: 0.940.
  double blink_squint_share = 0.25;
  double blink_detect = 0.35;
  double blink_full = 0.75;  // c of a full blink when the track has none
  double blink_full_min = 0.40, blink_full_max = 0.95;
  double squint_open = 0.20;  // lower lid closure at or below: eyeSquint 0
  double squint_full = 0.60;  // and at or above: eyeSquint 1

  ChannelMap* Find(const std::string& name);  // "jaw_open", "pucker", ... as in the JSON
  std::string Check() const;                  // empty if valid, else a one-line reason
};

// "jaw_open=0.15" -> the gain of that channel (FaceMapping::Find's names). Throws
// std::invalid_argument naming the flag and the valid names.
void ApplyGainOverride(FaceMapping& mapping, const std::string& assignment);

// The speaker levels the rule calibrates (see the top of this file).
struct RestCalibration {
  LipAperture aperture;
  double closed_aperture = 0.0, open_aperture = 1.0;
  double closed_jaw1 = 0.0;
  Eyelids open_upper_lid{0.2, 0.2};  // median upper lid height (appearance::LidHeights), per eye
  Eyelids open_lower_lid{0.1, 0.1};  // and the lower lid's
  Eyelids blink_full{0.5, 0.5};
  bool from_track = false;  // false: still the prior
};

// Batch calibration on the track's faces (frames in order): `track` as measured, `parameters`
// its manipulated parameters, one per frame (empty: the track's own).
RestCalibration CalibrateRest(const std::vector<articulatory::ParamsRecord>& track,
                              const LipAperture& aperture, const FaceMapping& mapping,
                              const std::vector<articulatory::Parameters>& parameters = {});
// Before any frame: closed = 0, open = at_mean + 1.64 Spread(), closed jaw1 = -1.64.
RestCalibration PriorRest(const LipAperture& aperture, const FaceMapping& mapping);

// The closed-rest rule's reading of one frame (`parameters` manipulated): the aperture relative
// to the speaker's closed (0) and open (1) levels, and how far apart the lips are drawn:
// clamp((relative - dead_zone) / (1 - dead_zone), 0, 1).
struct LipsApartness {
  double relative = 0.0, apart = 0.0;
};
LipsApartness LipsApart(const articulatory::ParamsRecord& record,
                        const articulatory::Parameters& parameters, const FaceMapping& mapping,
                        const RestCalibration& rest);

// One frame: `record` as measured, `parameters` its manipulated parameters. `previous` supplies
// what the frame did not measure (NaN eyelid or tongue cells). `head` is the head motion
// (HeadMotionAbout).
FaceState MapFaceState(const articulatory::ParamsRecord& record,
                       const articulatory::Parameters& parameters, const FaceMapping& mapping,
                       const RestCalibration& rest, const HeadMotion& head,
                       const FaceState& previous);

// Per-frame face states for a whole track as measured (as ControlsForTrack: frames without a
// face hold the last face's state, the neutral state before the first; head motion about the
// track's mean), with the manipulations applied here (Manipulate) before the mapping.
// `aperture` unset: LipAperture::FromTrack, else Generic. With `retarget` (the avatar's
// landmarks) and mapping.landmark_retarget, the blendshapes of its basis come from the speaker's
// landmarks (SpeakerLandmarks, the rest from the frames whose tracked inner-lip opening is at or
// below its `closed_quantile`), where the frame has landmarks and the track enough of them.
std::vector<FaceState> FaceStatesForTrack(const std::vector<articulatory::ParamsRecord>& track,
                                          const FaceMapping& mapping,
                                          const Manipulations& manipulations = {},
                                          std::optional<LipAperture> aperture = std::nullopt,
                                          const LandmarkRetarget* retarget = nullptr);

// What FaceStatesForTrack drives the avatar with, in the track's own columns: the parameters
// manipulated as it manipulates them (Manipulate), and the eyelids (eyelid_l, eyelid_r), tongue
// (tongue_tb .. tongue_tth) and head rotation (pose_R*) as it manipulates the face state's
// (delayed, then scaled or frozen about the mean over the track's faces); tongue_jh follows the
// driven jaw1. Head rotation and the tongue reach the face state unchanged, so these are what
// the avatar got; eyelids go through the blink mapping's clamp, which a scaled closure can
// meet where the face state's eyeBlink does not. Without manipulations, the track itself.
std::vector<articulatory::ParamsRecord> DrivenTrack(
    const std::vector<articulatory::ParamsRecord>& track, const Manipulations& manipulations);

// The speaker's side of the landmark retargeting: their closed rest (SpeakerLandmarks::rest())
// from the frames whose tracked inner-lip opening is among the most closed (at or below
// mapping.closed_quantile). nullopt as SpeakerLandmarks::FromTrack.
std::optional<SpeakerLandmarks> SpeakerClosedRest(
    const std::vector<articulatory::ParamsRecord>& track, const FaceMapping& mapping);

// A still rest image of `frame` (the stimuli's AAO: "resting position, closed mouth"): its head
// motion, gaze and eye blendshapes (eyeBlink, eyeLook, eyeSquint, eyeWide), every other
// blendshape 0 (jaw shut, lips together, brows and cheeks neutral), the tongue at rest.
FaceState RestFaceState(const FaceState& frame);

// One frame at a time (as ControlStream: delays look back, head motion about the first face),
// calibrating as frames arrive, from the prior. With `retarget` (not owned), the landmark
// retargeting starts at the first calibration, its speaker rest re-estimated with the rest.
class FaceStateStream {
 public:
  // `history` > 0 calibrates on the latest `history` faces only, holding at most twice that (live:
  // memory and the recalibration's cost stay bounded however long the session); 0 keeps every face.
  FaceStateStream(const FaceMapping& mapping, const Manipulations& manipulations,
                  const LipAperture& aperture, const LandmarkRetarget* retarget = nullptr,
                  std::size_t history = 0);
  FaceState Next(const articulatory::ParamsRecord& record);
  const RestCalibration& rest() const { return rest_; }
  // The frames from now on are fitted with another model (live's online calibration), whose
  // parameters are not comparable with the ones before: the faces so far are forgotten, and the
  // rest calibrated anew from the next ones (until then the prior, with `aperture`: the new
  // model's); the head motion keeps its reference.
  void Restart(const LipAperture& aperture);

 private:
  FaceMapping mapping_;
  FaceMapping rule_;  // the closed-rest rule with the retargeting's dead zone
  ParameterManipulator manipulator_;
  const LandmarkRetarget* retarget_;
  std::optional<SpeakerLandmarks> speaker_;
  RestCalibration rest_;
  std::vector<articulatory::ParamsRecord> seen_;           // faces so far, as measured
  std::vector<articulatory::Parameters> seen_parameters_;  // and manipulated
  std::size_t history_ = 0;
  long long faces_ = 0;  // seen in all
  bool have_reference_ = false;
  articulatory::HeadPose reference_;
  FaceState last_;
};

// The "face_state" section of a mapping file (controls.h's LoadMapping reads the rest):
//   "face_state": {"version": 1, "jaw_open": {"gain": .., "offset": .., "min": .., "max": ..},
//     ..., "head_rotation": .., "dead_zone": .., "eyelids": "landmarks" | "record", ...}
// A file without the section gives the defaults. Throws std::runtime_error naming the file and
// field on bad input.
FaceMapping LoadFaceMapping(const std::filesystem::path& path);
FaceMapping ParseFaceMapping(const std::string& json_text, const std::string& what);
std::string FaceMappingToJson(const FaceMapping& mapping);  // the section's object
// A whole mapping file: MappingToJson(controls) with the "face_state" section.
std::string MappingFileJson(const AvatarMapping& controls, const FaceMapping& face);

// The built-in head from a face state: jawOpen -> jaw_deg, mouthClose against jawOpen ->
// lip_closing, pucker/funnel - stretch -> lip_rounding, mouthUpperUp -> upper_lip_raise, brows
// -> brow_raise, eyeBlink -> eyelids (the subject's own eyes, as the avatar's), tongue and head.
struct BuiltinHeadScale {
  double jaw_deg_at_full = 28.0;  // jawOpen 1
  // The built-in head's lower lip meets the upper one (gap under 1.5 mm) only up to about 13
  // degrees of jaw: lips that meet hold the jaw at most here (in proportion to lip_closing).
  double closed_jaw_max_deg = 10.0;
  double rounding_at_full = 1.2;      // mouthPucker + mouthFunnel at 1
  double spread_at_full = 1.0;        // mouthStretch 1 -> lip_rounding -1
  double upper_lip_mm_at_full = 5.0;  // mouthUpperUp 1
  double brow_up_mm_at_full = 8.0;    // (browInnerUp + browOuterUp) / 2 at 1
  double brow_down_mm_at_full = 4.0;  // browDown 1
};
AvatarControls BuiltinHeadControls(const FaceState& state, const BuiltinHeadScale& scale = {});

}  // namespace avp::avatar

#include "avpuppet/avatar/face_mapping.h"

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "avpuppet/appearance/eyelids.h"
#include "avpuppet/avatar/channel_map_json.h"
#include "avpuppet/core/message_text.h"
#include "avpuppet/core/statistics.h"

namespace avp::avatar {
namespace {

using articulatory::kParameterCount;
using articulatory::ParamsRecord;
using B = Blendshape;
using nlohmann::json;

double Unit(double v) { return std::clamp(v, 0.0, 1.0); }
double Weight(const ChannelMap& c, double v) { return Unit(c.Apply(v)); }

// Head-frame inner-lip opening of a record's observed landmarks.
double ObservedAperture(const ParamsRecord& r) {
  return articulatory::InnerLipOpening(articulatory::ToHeadFrame(r.landmarks, r.head_to_image));
}

appearance::LidHeights LidsOf(const ParamsRecord& r, appearance::Region eye) {
  return appearance::LidHeightsOf(r.landmarks, eye);
}

// The open eye's lids: the median heights over frames, which blinks and smiles barely move.
appearance::LidHeights OpenLids(const std::vector<appearance::LidHeights>& lids) {
  std::vector<double> upper, lower;
  for (const appearance::LidHeights& l : lids) {
    upper.push_back(l.upper);
    lower.push_back(l.lower);
  }
  return {Median(upper), Median(lower)};
}

// The blink's closure: the upper lid's, less the part a squint brings (FaceMapping).
double BlinkClosure(const appearance::LidHeights& lids, double open_upper, double open_lower,
                    const FaceMapping& m) {
  return appearance::LandmarkClosure(lids.upper, open_upper) -
         m.blink_squint_share * appearance::LandmarkClosure(lids.lower, open_lower);
}

constexpr appearance::Region kEyes[] = {appearance::Region::kEyeLeft,
                                        appearance::Region::kEyeRight};

// The median of the peaks of the runs above `detect`; nullopt without a run.
std::optional<double> MedianBlinkPeak(const std::vector<double>& closure, double detect) {
  std::vector<double> peaks;
  double peak = -1.0;
  for (double c : closure) {
    if (c > detect) {
      peak = std::max(peak, c);
    } else if (peak >= 0) {
      peaks.push_back(peak);
      peak = -1.0;
    }
  }
  if (peak >= 0) peaks.push_back(peak);
  if (peaks.empty()) return std::nullopt;
  return Median(peaks);
}

}  // namespace

double LipAperture::Of(const articulatory::Parameters& p) const {
  double a = at_mean;
  for (int k = 0; k < kParameterCount; ++k) a += gradient[k] * p[k];
  return a;
}

double LipAperture::OfRecord(const ParamsRecord& r, const articulatory::Parameters& p) const {
  if (!r.has_landmarks) return Of(p);
  return ObservedAperture(r) + Of(p) - Of(r.parameters);
}

double LipAperture::Spread() const {
  double s = 0;
  for (double g : gradient) s += g * g;
  return std::sqrt(s);
}

LipAperture LipAperture::FromModel(const articulatory::ArticulatoryModel& model) {
  return {model.MeanInnerLipOpening(), model.InnerLipOpeningGradient()};
}

std::optional<LipAperture> LipAperture::FromTrack(const std::vector<ParamsRecord>& track) {
  constexpr int n = kParameterCount + 1;
  Eigen::Matrix<double, n, n> ata = Eigen::Matrix<double, n, n>::Zero();
  Eigen::Matrix<double, n, 1> atb = Eigen::Matrix<double, n, 1>::Zero();
  int rows = 0;
  for (const ParamsRecord& r : track) {
    if (!r.success || !r.has_landmarks) continue;
    Eigen::Matrix<double, n, 1> x;
    x[0] = 1.0;
    for (int k = 0; k < kParameterCount; ++k) x[k + 1] = r.parameters[k];
    ata += x * x.transpose();
    atb += x * ObservedAperture(r);
    ++rows;
  }
  if (rows < 20) return std::nullopt;
  ata.diagonal().array() += 1e-6;
  const Eigen::Matrix<double, n, 1> c = ata.ldlt().solve(atb);
  LipAperture a;
  a.at_mean = c[0];
  for (int k = 0; k < kParameterCount; ++k) a.gradient[k] = c[k + 1];
  return a;
}

LipAperture LipAperture::Generic() {
  LipAperture a;
  a.at_mean = 1.64;  // the prior's closed level (0) 1.64 SD below the mean
  a.gradient[articulatory::kJaw1] = 0.7;
  a.gradient[articulatory::kLips2] = -0.7;
  return a;
}

ChannelMap* FaceMapping::Find(const std::string& name) {
  if (name == "jaw_open") return &jaw_open;
  if (name == "pucker") return &pucker;
  if (name == "funnel") return &funnel;
  if (name == "stretch") return &stretch;
  if (name == "upper_up") return &upper_up;
  if (name == "roll_upper") return &roll_upper;
  if (name == "lower_down") return &lower_down;
  if (name == "roll_lower") return &roll_lower;
  if (name == "brow_inner_up") return &brow_inner_up;
  if (name == "brow_outer_up") return &brow_outer_up;
  if (name == "brow_down") return &brow_down;
  return nullptr;
}

namespace {
constexpr const char* kChannelNames[] = {
    "jaw_open",   "pucker",     "funnel",        "stretch",       "upper_up", "roll_upper",
    "lower_down", "roll_lower", "brow_inner_up", "brow_outer_up", "brow_down"};
}  // namespace

void ApplyGainOverride(FaceMapping& mapping, const std::string& assignment) {
  const auto [name, value] = SplitAssignment(assignment, "--gain", "");
  if (ChannelMap* channel = mapping.Find(name)) {
    channel->gain = value;
    return;
  }
  std::string names;
  for (const char* n : kChannelNames) names += std::string(names.empty() ? "" : ", ") + n;
  std::string hint;
  for (const std::string_view p : articulatory::kParameterNames)
    if (p == name) hint = "; to scale a parameter's movement use --scale " + assignment;
  throw std::invalid_argument("--gain " + assignment + ": unknown face-state channel '" + name +
                              "' (" + names + ")" + hint);
}

std::string FaceMapping::Check() const {
  if (!(closed_quantile >= 0 && closed_quantile < open_quantile && open_quantile <= 1))
    return "face_state: need 0 <= closed_quantile < open_quantile <= 1";
  if (!(dead_zone >= 0 && dead_zone < 1)) return "face_state: dead_zone must be in [0, 1)";
  if (!(retarget_dead_zone >= 0 && retarget_dead_zone < 1))
    return "face_state: retarget_dead_zone must be in [0, 1)";
  if (!(shut_interior >= 0)) return "face_state: shut_interior must be at least 0";
  if (!(shut_reach >= 0)) return "face_state: shut_reach must be at least 0";
  if (min_calibration_frames < 1 || recalibrate_every < 1)
    return "face_state: min_calibration_frames and recalibrate_every must be at least 1";
  if (!(blink_open >= 0 && blink_open < blink_full_min && blink_full_min <= blink_full &&
        blink_full <= blink_full_max && blink_full_max <= 1))
    return "face_state: need 0 <= blink_open < blink_full_min <= blink_full <= blink_full_max "
           "<= 1";
  if (!(squint_open >= 0 && squint_open < squint_full && squint_full <= 1))
    return "face_state: need 0 <= squint_open < squint_full <= 1";
  if (!(blink_squint_share >= 0 && blink_squint_share <= 1))
    return "face_state: blink_squint_share must be in [0, 1]";
  return {};
}

RestCalibration PriorRest(const LipAperture& aperture, const FaceMapping& mapping) {
  RestCalibration rest;
  rest.aperture = aperture;
  rest.closed_aperture = 0.0;  // the inner lip points touch
  rest.open_aperture = std::max(aperture.at_mean + 1.64 * aperture.Spread(), 1e-3);
  rest.closed_jaw1 = -1.64;
  rest.blink_full = {mapping.blink_full, mapping.blink_full};
  return rest;
}

RestCalibration CalibrateRest(const std::vector<ParamsRecord>& track, const LipAperture& aperture,
                              const FaceMapping& mapping,
                              const std::vector<articulatory::Parameters>& parameters) {
  RestCalibration rest = PriorRest(aperture, mapping);
  std::vector<double> apertures, jaw;
  std::vector<appearance::LidHeights> lids[2];
  for (std::size_t i = 0; i < track.size(); ++i) {
    const ParamsRecord& r = track[i];
    if (!r.success) continue;
    const articulatory::Parameters& p = parameters.empty() ? r.parameters : parameters[i];
    apertures.push_back(aperture.OfRecord(r, p));
    jaw.push_back(p[articulatory::kJaw1]);
    if (r.has_landmarks)
      for (int e = 0; e < 2; ++e) lids[e].push_back(LidsOf(r, kEyes[e]));
  }
  if (apertures.empty()) return rest;
  rest.closed_aperture = Percentile(apertures, 100 * mapping.closed_quantile);
  rest.open_aperture =
      std::max(Percentile(apertures, 100 * mapping.open_quantile), rest.closed_aperture + 1e-6);
  rest.closed_jaw1 = Percentile(jaw, 100 * mapping.closed_quantile);
  for (int e = 0; e < 2; ++e) {
    if (lids[e].empty()) continue;
    const appearance::LidHeights open = OpenLids(lids[e]);
    rest.open_upper_lid.*appearance::EyelidOf(kEyes[e]) = open.upper;
    rest.open_lower_lid.*appearance::EyelidOf(kEyes[e]) = open.lower;
    std::vector<double> closure;
    for (const appearance::LidHeights& l : lids[e])
      closure.push_back(BlinkClosure(l, open.upper, open.lower, mapping));
    // Nine tenths of the median peak: the tracker's lid points stop at a different height on
    // each shut eye (d18: 0.73 and 0.60), and a blink a little short of the median is still
    // a shut eye.
    const std::optional<double> peak = MedianBlinkPeak(closure, mapping.blink_detect);
    const double full = peak ? 0.9 * *peak : mapping.blink_full;
    rest.blink_full.*appearance::EyelidOf(kEyes[e]) =
        std::clamp(full, mapping.blink_full_min, mapping.blink_full_max);
  }
  rest.from_track = true;
  return rest;
}

LipsApartness LipsApart(const ParamsRecord& r, const articulatory::Parameters& p,
                        const FaceMapping& m, const RestCalibration& rest) {
  const double range = rest.open_aperture - rest.closed_aperture;
  // The frame's own opening and what the manipulations changed (LipAperture::OfRecord's terms).
  const double tracked = (rest.aperture.OfRecord(r, r.parameters) - rest.closed_aperture) / range;
  const double moved = (rest.aperture.Of(p) - rest.aperture.Of(r.parameters)) / range;
  double relative = tracked + moved;
  // Lips the pixels show shut, and whose tracked points are not far apart, are at the closed
  // level, moved only by what the manipulations changed.
  if (r.has_landmarks && std::isfinite(r.mouth_interior) && r.mouth_interior <= m.shut_interior &&
      tracked <= m.shut_reach)
    relative = std::min(relative, moved);
  return {relative, Unit((relative - m.dead_zone) / (1.0 - m.dead_zone))};
}

FaceState MapFaceState(const ParamsRecord& r, const articulatory::Parameters& p,
                       const FaceMapping& m, const RestCalibration& rest, const HeadMotion& head,
                       const FaceState& previous) {
  FaceState s;
  const double jaw_open = Weight(m.jaw_open, p[articulatory::kJaw1] - rest.closed_jaw1);
  const double apart = LipsApart(r, p, m, rest).apart;
  s[B::kJawOpen] = jaw_open;
  s[B::kMouthClose] = jaw_open * (1.0 - apart);

  const double lips1 = p[articulatory::kLips1], lips2 = p[articulatory::kLips2];
  const double lips3 = p[articulatory::kLips3], eyebrow = p[articulatory::kEyebrow];
  s[B::kMouthPucker] = Weight(m.pucker, lips1);
  s[B::kMouthFunnel] = Weight(m.funnel, lips1);
  s[B::kMouthStretchLeft] = s[B::kMouthStretchRight] = Weight(m.stretch, lips1);
  // Lips that meet cannot show the upper teeth: the raise goes with the opening.
  s[B::kMouthUpperUpLeft] = s[B::kMouthUpperUpRight] = apart * Weight(m.upper_up, lips3);
  s[B::kMouthRollUpper] = Weight(m.roll_upper, lips3);
  s[B::kMouthLowerDownLeft] = s[B::kMouthLowerDownRight] = apart * Weight(m.lower_down, lips2);
  s[B::kMouthRollLower] = (1.0 - apart) * Weight(m.roll_lower, lips2);
  s[B::kBrowInnerUp] = Weight(m.brow_inner_up, eyebrow);
  s[B::kBrowOuterUpLeft] = s[B::kBrowOuterUpRight] = Weight(m.brow_outer_up, eyebrow);
  s[B::kBrowDownLeft] = s[B::kBrowDownRight] = Weight(m.brow_down, eyebrow);

  const B blink_of[2] = {B::kEyeBlinkLeft, B::kEyeBlinkRight};
  const B squint_of[2] = {B::kEyeSquintLeft, B::kEyeSquintRight};
  for (int e = 0; e < 2; ++e) {
    const auto member = appearance::EyelidOf(kEyes[e]);
    double blink = r.eyelid.*member;
    if (m.eyelids == EyelidSource::kLandmarks && r.has_landmarks) {
      const appearance::LidHeights lids = LidsOf(r, kEyes[e]);
      const double c =
          BlinkClosure(lids, rest.open_upper_lid.*member, rest.open_lower_lid.*member, m);
      blink = (c - m.blink_open) / (rest.blink_full.*member - m.blink_open);
      const double l = appearance::LandmarkClosure(lids.lower, rest.open_lower_lid.*member);
      s[squint_of[e]] = Unit((l - m.squint_open) / (m.squint_full - m.squint_open));
    } else {
      s[squint_of[e]] = previous[squint_of[e]];
    }
    s[blink_of[e]] = std::isfinite(blink) ? Unit(blink) : previous[blink_of[e]];
  }

  // The tongue as measured (held where the frame did not give it); JH follows the jaw.
  const TongueShape shape = r.tongue.Shape(), last = previous.tongue.Shape();
  TongueShape held;
  for (const auto& [member, name] : TongueShape::kChannels)
    held.*member = std::isfinite(shape.*member) ? shape.*member : last.*member;
  s.tongue = Tongue::Of(p[articulatory::kJaw1], held);
  s.head = head;
  return s;
}

std::optional<SpeakerLandmarks> SpeakerClosedRest(const std::vector<ParamsRecord>& track,
                                                  const FaceMapping& mapping) {
  std::vector<double> opening(track.size(), 0.0), faces;
  for (std::size_t i = 0; i < track.size(); ++i)
    if (track[i].success && track[i].has_landmarks)
      faces.push_back(opening[i] = ObservedAperture(track[i]));
  if (faces.empty()) return std::nullopt;
  const double closed = Percentile(faces, 100 * mapping.closed_quantile);
  std::vector<bool> is_closed(track.size(), false);
  for (std::size_t i = 0; i < track.size(); ++i)
    is_closed[i] = track[i].success && track[i].has_landmarks && opening[i] <= closed;
  return SpeakerLandmarks::FromTrack(track, is_closed);
}

namespace {

// The closed-rest rule with the landmarks' dead zone.
FaceMapping RetargetRule(const FaceMapping& mapping) {
  FaceMapping narrow = mapping;
  narrow.dead_zone = mapping.retarget_dead_zone;
  return narrow;
}

// The retarget's blendshapes of `state` for one frame with landmarks (`p` manipulated; `rule`
// from RetargetRule). The closed-rest rule on the landmarks: within the dead zone the inner lips'
// targets meet (their vertical distance from the rest's shrinks to 0, the midline kept), opening
// fully by the open level.
void Retarget(const LandmarkRetarget& retarget, const SpeakerLandmarks& speaker,
              const ParamsRecord& r, const articulatory::Parameters& p, const FaceMapping& rule,
              const RestCalibration& rest, const FaceState& previous, FaceState& state) {
  std::optional<Shape68> d = speaker.Displacement(r, p);
  if (!d) return;
  const LipsApartness lips = LipsApart(r, p, rule, rest);
  const double keep = lips.relative > 0 ? std::clamp(lips.apart / lips.relative, 0.0, 1.0) : 0.0;
  for (const auto& [upper, lower] : landmark::kInnerLipPairs) {
    const double mid = ((*d)[upper].y + (*d)[lower].y) / 2;
    const double half = ((*d)[lower].y - (*d)[upper].y) / 2 * keep;
    (*d)[upper].y = mid - half;
    (*d)[lower].y = mid + half;
  }
  // The descent starts from the previous frame with mouthClose at 0: started at mouthClose =
  // jawOpen (which the rule below sets), the linked bounds hold the two together.
  FaceState start = previous;
  start[Blendshape::kMouthClose] = 0.0;
  retarget.Solve(*d, start, state);
  // Within the dead zone the lips meet over whatever the jaw does: mouthClose = jawOpen.
  if (lips.apart <= 0.0) state[Blendshape::kMouthClose] = state[Blendshape::kJawOpen];
}

// One channel of a whole track's items (face states or records, one per record of `track`)
// manipulated in place: `value(item)` is a reference to the channel's number in an item.
template <typename Item, typename Value>
void ManipulateChannel(const std::vector<ParamsRecord>& track, std::vector<Item>& items,
                       const Manipulations& m, const std::string& channel, Value&& value) {
  std::vector<double> times, values;
  std::vector<bool> faces;
  for (const ParamsRecord& r : track) {
    times.push_back(r.timestamp_s);
    faces.push_back(r.success);
  }
  for (Item& item : items) values.push_back(value(item));
  internal::ManipulateSeries(times, faces, values, m, channel, false);
  for (std::size_t i = 0; i < items.size(); ++i) value(items[i]) = values[i];
}

// The manipulations of the eyelids (eyeBlink and eyeSquint, both eyes), the tongue (TB, TD,
// TTV, TTH) and the head rotation (pitch, yaw, roll), on the states of a whole track.
void ManipulateFaceStates(const std::vector<ParamsRecord>& track, const Manipulations& m,
                          std::vector<FaceState>& states) {
  const auto series = [&](const std::string& channel, auto&& value) {
    ManipulateChannel(track, states, m, channel, value);
  };
  for (const B b : {B::kEyeBlinkLeft, B::kEyeBlinkRight, B::kEyeSquintLeft, B::kEyeSquintRight})
    series("eyelids", [b](FaceState& s) -> double& { return s[b]; });
  for (double Tongue::*member : {&Tongue::tb, &Tongue::td, &Tongue::ttv, &Tongue::tth})
    series("tongue", [member](FaceState& s) -> double& { return s.tongue.*member; });
  for (double HeadMotion::*member : {&HeadMotion::rx, &HeadMotion::ry, &HeadMotion::rz})
    series("head_rotation", [member](FaceState& s) -> double& { return s.head.*member; });
  for (FaceState& s : states)
    for (const B b : {B::kEyeBlinkLeft, B::kEyeBlinkRight, B::kEyeSquintLeft, B::kEyeSquintRight})
      s[b] = std::clamp(s[b], 0.0, 1.0);
}

}  // namespace

std::vector<FaceState> FaceStatesForTrack(const std::vector<ParamsRecord>& track,
                                          const FaceMapping& mapping,
                                          const Manipulations& manipulations,
                                          std::optional<LipAperture> aperture,
                                          const LandmarkRetarget* retarget) {
  if (const std::string error = mapping.Check(); !error.empty()) throw std::invalid_argument(error);
  if (!aperture) aperture = LipAperture::FromTrack(track);
  std::vector<ParamsRecord> manipulated = track;
  Manipulate(manipulated, manipulations);
  std::vector<articulatory::Parameters> parameters;
  parameters.reserve(track.size());
  for (const ParamsRecord& r : manipulated) parameters.push_back(r.parameters);
  const RestCalibration rest =
      CalibrateRest(track, aperture.value_or(LipAperture::Generic()), mapping, parameters);
  const articulatory::HeadPose mean = MeanHeadPosition(track);
  std::optional<SpeakerLandmarks> speaker;
  if (retarget && mapping.landmark_retarget) speaker = SpeakerClosedRest(track, mapping);
  const FaceMapping narrow = RetargetRule(mapping);
  std::vector<FaceState> states;
  states.reserve(track.size());
  FaceState last;
  for (std::size_t i = 0; i < track.size(); ++i) {
    const ParamsRecord& r = track[i];
    if (r.success) {
      const FaceState previous = last;
      last = MapFaceState(
          r, parameters[i], mapping, rest,
          HeadMotionAbout(r.pose, mean, mapping.head_rotation, mapping.head_translation), last);
      if (speaker) Retarget(*retarget, *speaker, r, parameters[i], narrow, rest, previous, last);
    }
    states.push_back(last);
  }
  ManipulateFaceStates(track, manipulations, states);
  return states;
}

std::vector<ParamsRecord> DrivenTrack(const std::vector<ParamsRecord>& track,
                                      const Manipulations& manipulations) {
  std::vector<ParamsRecord> driven = track;
  Manipulate(driven, manipulations);
  // As ManipulateFaceStates, on the records' columns.
  const auto series = [&](const std::string& channel, auto&& value) {
    ManipulateChannel(track, driven, manipulations, channel, value);
  };
  // (Each member copied out of the channel: clang 14 cannot capture a structured binding.)
  for (const auto& channel : Eyelids::kChannels) {
    double Eyelids::*member = channel.member;
    series("eyelids", [member](ParamsRecord& r) -> double& { return r.eyelid.*member; });
  }
  for (const auto& channel : Tongue::kChannels) {
    double Tongue::*member = channel.member;
    if (member != &Tongue::jh)
      series("tongue", [member](ParamsRecord& r) -> double& { return r.tongue.*member; });
  }
  using articulatory::HeadPose;
  for (double HeadPose::*member : {&HeadPose::rx_rad, &HeadPose::ry_rad, &HeadPose::rz_rad})
    series("head_rotation", [member](ParamsRecord& r) -> double& { return r.pose.*member; });
  for (ParamsRecord& r : driven)
    if (std::isfinite(r.tongue.jh)) r.tongue.jh = r.parameters[articulatory::kJaw1];
  return driven;
}

FaceState RestFaceState(const FaceState& frame) {
  FaceState rest;
  rest.head = frame.head;
  rest.left_eye = frame.left_eye;
  rest.right_eye = frame.right_eye;
  for (int b = 0; b < kBlendshapeCount; ++b)
    if (kBlendshapeNames[static_cast<std::size_t>(b)].substr(0, 3) == "eye")
      rest.blendshapes[static_cast<std::size_t>(b)] =
          frame.blendshapes[static_cast<std::size_t>(b)];
  return rest;
}

FaceStateStream::FaceStateStream(const FaceMapping& mapping, const Manipulations& manipulations,
                                 const LipAperture& aperture, const LandmarkRetarget* retarget,
                                 std::size_t history)
    : mapping_(mapping),
      rule_(RetargetRule(mapping)),
      manipulator_(manipulations),
      retarget_(retarget),
      rest_(PriorRest(aperture, mapping)),
      history_(history) {
  if (const std::string error = mapping.Check(); !error.empty()) throw std::invalid_argument(error);
}

void FaceStateStream::Restart(const LipAperture& aperture) {
  seen_.clear();
  seen_parameters_.clear();
  faces_ = 0;
  rest_ = PriorRest(aperture, mapping_);
}

FaceState FaceStateStream::Next(const ParamsRecord& record) {
  if (!record.success) return last_;
  if (!have_reference_) {
    reference_ = record.pose;
    have_reference_ = true;
  }
  const ParamsRecord& r = record;
  const articulatory::Parameters p = manipulator_.Next(r.timestamp_s, r.parameters);
  seen_.push_back(r);
  seen_parameters_.push_back(p);
  const long long n = ++faces_;
  const bool calibrate = n >= mapping_.min_calibration_frames &&
                         (n - mapping_.min_calibration_frames) % mapping_.recalibrate_every == 0;
  // The faces beyond the history go in one cut, when a calibration needs the latest ones (or
  // at twice the history): not one at a time, which would move the whole history every frame.
  if (history_ > 0 && seen_.size() > history_ && (calibrate || seen_.size() >= 2 * history_)) {
    const auto excess = static_cast<std::ptrdiff_t>(seen_.size() - history_);
    seen_.erase(seen_.begin(), seen_.begin() + excess);
    seen_parameters_.erase(seen_parameters_.begin(), seen_parameters_.begin() + excess);
  }
  if (calibrate) {
    rest_ = CalibrateRest(seen_, rest_.aperture, mapping_, seen_parameters_);
    if (retarget_ && mapping_.landmark_retarget) speaker_ = SpeakerClosedRest(seen_, mapping_);
  } else if (!rest_.from_track && r.has_landmarks) {
    // Until the track calibrates, the open eye is the median of the frames so far.
    for (int e = 0; e < 2; ++e) {
      std::vector<appearance::LidHeights> lids;
      for (const ParamsRecord& s : seen_)
        if (s.has_landmarks) lids.push_back(LidsOf(s, kEyes[e]));
      const appearance::LidHeights open = OpenLids(lids);
      rest_.open_upper_lid.*appearance::EyelidOf(kEyes[e]) = open.upper;
      rest_.open_lower_lid.*appearance::EyelidOf(kEyes[e]) = open.lower;
    }
  }
  const FaceState previous = last_;
  last_ = MapFaceState(
      r, p, mapping_, rest_,
      HeadMotionAbout(r.pose, reference_, mapping_.head_rotation, mapping_.head_translation),
      last_);
  if (speaker_) Retarget(*retarget_, *speaker_, r, p, rule_, rest_, previous, last_);
  return last_;
}

FaceMapping ParseFaceMapping(const std::string& json_text, const std::string& what) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e400
    throw std::runtime_error(what + ": not valid JSON (" + OneLine(e.what()) + ")");
  }
  FaceMapping m;
  if (!j.is_object() || !j.contains("face_state")) return m;
  const json& f = j["face_state"];
  if (!f.is_object()) throw std::runtime_error(what + ": face_state must be an object");
  const auto number = [&](const json& v, const std::string& field) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      throw std::runtime_error(what + ": face_state." + field + " must be a finite number");
    return v.get<double>();
  };
  const auto integer = [&](const json& v, const std::string& field) {
    if (!v.is_number_integer())
      throw std::runtime_error(what + ": face_state." + field + " must be an integer");
    return v.get<int>();
  };
  for (auto it = f.begin(); it != f.end(); ++it) {
    const std::string& key = it.key();
    if (key == "version") {
      if (integer(*it, key) > FaceMapping::kFormatVersion)
        throw std::runtime_error(what + ": face_state.version " + it->dump() +
                                 " is newer than this program reads (" +
                                 std::to_string(FaceMapping::kFormatVersion) + ")");
    } else if (ChannelMap* c = m.Find(key)) {
      internal::ReadChannelMap(*it, what, "face_state." + key, *c);
    } else if (key == "eyelids") {
      const std::string v = it->is_string() ? it->get<std::string>() : "";
      if (v == "landmarks")
        m.eyelids = EyelidSource::kLandmarks;
      else if (v == "record")
        m.eyelids = EyelidSource::kRecord;
      else
        throw std::runtime_error(what + ": face_state.eyelids must be \"landmarks\" or \"record\"");
    } else if (key == "retarget") {
      const std::string v = it->is_string() ? it->get<std::string>() : "";
      if (v == "landmarks")
        m.landmark_retarget = true;
      else if (v == "gains")
        m.landmark_retarget = false;
      else
        throw std::runtime_error(what + ": face_state.retarget must be \"landmarks\" or \"gains\"");
    } else if (key == "min_calibration_frames") {
      m.min_calibration_frames = integer(*it, key);
    } else if (key == "recalibrate_every") {
      m.recalibrate_every = integer(*it, key);
    } else {
      double* field = key == "head_rotation"        ? &m.head_rotation
                      : key == "head_translation"   ? &m.head_translation
                      : key == "closed_quantile"    ? &m.closed_quantile
                      : key == "open_quantile"      ? &m.open_quantile
                      : key == "dead_zone"          ? &m.dead_zone
                      : key == "retarget_dead_zone" ? &m.retarget_dead_zone
                      : key == "shut_interior"      ? &m.shut_interior
                      : key == "shut_reach"         ? &m.shut_reach
                      : key == "blink_open"         ? &m.blink_open
                      : key == "blink_detect"       ? &m.blink_detect
                      : key == "blink_full"         ? &m.blink_full
                      : key == "blink_full_min"     ? &m.blink_full_min
                      : key == "blink_full_max"     ? &m.blink_full_max
                      : key == "squint_open"        ? &m.squint_open
                      : key == "squint_full"        ? &m.squint_full
                      : key == "blink_squint_share" ? &m.blink_squint_share
                                                    : nullptr;
      if (!field) throw std::runtime_error(what + ": unknown field face_state." + key);
      *field = number(*it, key);
    }
  }
  if (const std::string error = m.Check(); !error.empty())
    throw std::runtime_error(what + ": " + error);
  return m;
}

FaceMapping LoadFaceMapping(const std::filesystem::path& path) {
  return WithFileErrors(path, [&] {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read mapping " + path.string());
    std::ostringstream text;
    text << in.rdbuf();
    return ParseFaceMapping(text.str(), path.string());
  });
}

std::string FaceMappingToJson(const FaceMapping& mapping) {
  json f;
  f["version"] = FaceMapping::kFormatVersion;
  FaceMapping copy = mapping;
  for (const char* name : kChannelNames) {
    const ChannelMap& c = *copy.Find(name);
    f[name] = internal::ChannelMapJson(c);
  }
  f["head_rotation"] = mapping.head_rotation;
  f["head_translation"] = mapping.head_translation;
  f["closed_quantile"] = mapping.closed_quantile;
  f["open_quantile"] = mapping.open_quantile;
  f["dead_zone"] = mapping.dead_zone;
  f["min_calibration_frames"] = mapping.min_calibration_frames;
  f["recalibrate_every"] = mapping.recalibrate_every;
  f["eyelids"] = mapping.eyelids == EyelidSource::kLandmarks ? "landmarks" : "record";
  f["retarget"] = mapping.landmark_retarget ? "landmarks" : "gains";
  f["retarget_dead_zone"] = mapping.retarget_dead_zone;
  f["shut_interior"] = mapping.shut_interior;
  f["shut_reach"] = mapping.shut_reach;
  f["blink_open"] = mapping.blink_open;
  f["blink_detect"] = mapping.blink_detect;
  f["blink_full"] = mapping.blink_full;
  f["blink_full_min"] = mapping.blink_full_min;
  f["blink_full_max"] = mapping.blink_full_max;
  f["squint_open"] = mapping.squint_open;
  f["squint_full"] = mapping.squint_full;
  f["blink_squint_share"] = mapping.blink_squint_share;
  return f.dump(2);
}

std::string MappingFileJson(const AvatarMapping& controls, const FaceMapping& face) {
  json j = json::parse(MappingToJson(controls));
  j["face_state"] = json::parse(FaceMappingToJson(face));
  return j.dump(2) + "\n";
}

AvatarControls BuiltinHeadControls(const FaceState& s, const BuiltinHeadScale& k) {
  AvatarControls c;
  const double jaw_open = s[B::kJawOpen];
  // The lips meet when mouthClose reaches jawOpen; with the jaw shut they are closed already.
  c.lip_closing = jaw_open > 1e-6 ? Unit(s[B::kMouthClose] / jaw_open) : 1.0;
  const double jaw_deg = k.jaw_deg_at_full * jaw_open;
  c.jaw_deg = jaw_deg - c.lip_closing * std::max(0.0, jaw_deg - k.closed_jaw_max_deg);
  const double stretch = (s[B::kMouthStretchLeft] + s[B::kMouthStretchRight]) / 2;
  c.lip_rounding = k.rounding_at_full * Unit(s[B::kMouthPucker] + s[B::kMouthFunnel]) -
                   k.spread_at_full * stretch;
  c.upper_lip_raise =
      k.upper_lip_mm_at_full * (s[B::kMouthUpperUpLeft] + s[B::kMouthUpperUpRight]) / 2;
  const double up =
      (s[B::kBrowInnerUp] + (s[B::kBrowOuterUpLeft] + s[B::kBrowOuterUpRight]) / 2) / 2;
  const double down = (s[B::kBrowDownLeft] + s[B::kBrowDownRight]) / 2;
  c.brow_raise = k.brow_up_mm_at_full * up - k.brow_down_mm_at_full * down;
  c.eyelid = {s[B::kEyeBlinkLeft], s[B::kEyeBlinkRight]};
  c.tongue = Tongue::Of(0.0, s.tongue.Shape());  // the jaw rotation carries the tongue
  c.head = s.head;
  return c;
}

}  // namespace avp::avatar

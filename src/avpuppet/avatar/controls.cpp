#include "avpuppet/avatar/controls.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "avpuppet/avatar/channel_map_json.h"
#include "avpuppet/core/message_text.h"

namespace avp::avatar {
namespace {

using articulatory::kParameterCount;
using articulatory::kParameterNames;
using articulatory::ParamsRecord;
using nlohmann::json;

constexpr const char* kFormat = "avpuppet-avatar-mapping";

int ParameterIndex(const std::string& name, const std::string& flag) {
  for (int k = 0; k < kParameterCount; ++k)
    if (kParameterNames[k] == name) return k;
  throw std::invalid_argument(flag + ": unknown parameter '" + name +
                              "' (jaw1, lips1, lips2, lips3, eyebrow)");
}

// The channels a manipulation can take beyond the parameters.
constexpr std::string_view kOtherChannels[] = {"eyelids", "tongue", "head_rotation"};

bool IsOtherChannel(const std::string& name) {
  return std::find(std::begin(kOtherChannels), std::end(kOtherChannels), name) !=
         std::end(kOtherChannels);
}

void CheckChannel(const std::string& name, const std::string& flag) {
  if (IsOtherChannel(name)) return;
  for (int k = 0; k < kParameterCount; ++k)
    if (kParameterNames[k] == name) return;
  throw std::invalid_argument(flag + ": unknown channel '" + name +
                              "' (jaw1, lips1, lips2, lips3, eyebrow, eyelids, tongue, "
                              "head_rotation)");
}

}  // namespace

void internal::ReadChannelMap(const json& object, const std::string& what, const std::string& field,
                              ChannelMap& channel) {
  if (!object.is_object()) throw std::runtime_error(what + ": " + field + " must be an object");
  for (auto f = object.begin(); f != object.end(); ++f) {
    const std::string name = field + "." + f.key();
    double* value = f.key() == "gain"     ? &channel.gain
                    : f.key() == "offset" ? &channel.offset
                    : f.key() == "min"    ? &channel.min
                    : f.key() == "max"    ? &channel.max
                                          : nullptr;
    if (!value) throw std::runtime_error(what + ": unknown field " + name);
    if (!f->is_number() || !std::isfinite(f->get<double>()))
      throw std::runtime_error(what + ": " + name + " must be a finite number");
    *value = f->get<double>();
  }
  if (channel.min > channel.max)
    throw std::runtime_error(what + ": " + field + ".min is above its max");
}

json internal::ChannelMapJson(const ChannelMap& c) {
  return {{"gain", c.gain}, {"offset", c.offset}, {"min", c.min}, {"max", c.max}};
}

std::pair<std::string, double> SplitAssignment(const std::string& text, const std::string& flag,
                                               std::string_view unit) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos)
    throw std::invalid_argument(flag + " " + text + ": expected NAME=VALUE");
  std::string value = text.substr(eq + 1);
  if (!unit.empty() && value.size() > unit.size() &&
      value.compare(value.size() - unit.size(), unit.size(), unit) == 0)
    value.resize(value.size() - unit.size());
  std::size_t used = 0;
  double number = 0.0;
  try {
    number = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != value.size() || !std::isfinite(number))
    throw std::invalid_argument(flag + " " + text + ": '" + text.substr(eq + 1) +
                                "' is not a number");
  return {text.substr(0, eq), number};
}

double ChannelMap::Apply(double value) const { return std::clamp(offset + gain * value, min, max); }

articulatory::Parameters ClosedRestParameters(const AvatarMapping& mapping) {
  // The input that maps to `target` (clamped to the channel's range); 0 for a dead channel.
  const auto input_for = [](const ChannelMap& c, double target) {
    if (c.gain == 0.0) return 0.0;
    return (std::clamp(target, c.min, c.max) - c.offset) / c.gain;
  };
  articulatory::Parameters p{};
  // As closed as each channel allows: 0 degrees is the rig's closed jaw, 1 full lip closing.
  p[articulatory::kJaw1] = input_for(mapping.jaw1, std::max(mapping.jaw1.min, 0.0));
  p[articulatory::kLips1] = input_for(mapping.lips1, 0.0);
  p[articulatory::kLips2] = input_for(mapping.lips2, std::min(mapping.lips2.max, 1.0));
  p[articulatory::kLips3] = input_for(mapping.lips3, 0.0);
  p[articulatory::kEyebrow] = input_for(mapping.eyebrow, 0.0);
  return p;
}

ChannelMap* AvatarMapping::Find(const std::string& parameter) {
  if (parameter == "jaw1") return &jaw1;
  if (parameter == "lips1") return &lips1;
  if (parameter == "lips2") return &lips2;
  if (parameter == "lips3") return &lips3;
  if (parameter == "eyebrow") return &eyebrow;
  return nullptr;
}

AvatarMapping LoadMapping(const std::filesystem::path& path) {
  return WithFileErrors(path, [&] {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read mapping " + path.string());
    std::ostringstream text;
    text << in.rdbuf();
    json j;
    try {
      j = json::parse(text.str());
    } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e400
      throw std::runtime_error(path.string() + ": not valid JSON (" + OneLine(e.what()) + ")");
    }
    if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
      throw std::runtime_error(path.string() + ": not an avatar mapping (format is not \"" +
                               kFormat + "\")");
    AvatarMapping mapping;
    const auto number = [&](const json& v, const std::string& field) {
      if (!v.is_number() || !std::isfinite(v.get<double>()))
        throw std::runtime_error(path.string() + ": " + field + " must be a finite number");
      return v.get<double>();
    };
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& key = it.key();
      if (key == "format" || key == "version" || key == "face_state") continue;
      if (key == "head_rotation") {
        mapping.head_rotation = number(*it, key);
      } else if (key == "head_translation") {
        mapping.head_translation = number(*it, key);
      } else if (ChannelMap* channel = mapping.Find(key)) {
        internal::ReadChannelMap(*it, path.string(), key, *channel);
      } else {
        throw std::runtime_error(path.string() + ": unknown field " + key);
      }
    }
    return mapping;
  });
}

std::string MappingToJson(const AvatarMapping& mapping) {
  json j;
  j["format"] = kFormat;
  j["version"] = AvatarMapping::kFormatVersion;
  AvatarMapping copy = mapping;
  for (std::string_view name : kParameterNames) {
    const ChannelMap& c = *copy.Find(std::string(name));
    j[std::string(name)] = internal::ChannelMapJson(c);
  }
  j["head_rotation"] = mapping.head_rotation;
  j["head_translation"] = mapping.head_translation;
  return j.dump(2) + "\n";
}

void ApplyGainOverride(AvatarMapping& mapping, const std::string& assignment) {
  const auto [name, value] = SplitAssignment(assignment, "--gain", "");
  ChannelMap* channel = mapping.Find(name);
  if (!channel) ParameterIndex(name, "--gain");  // throws the message with the valid names
  channel->gain = value;
}

double ParseDuration(const std::string& value, const std::string& flag) {
  const bool milliseconds = value.size() > 2 && value.compare(value.size() - 2, 2, "ms") == 0;
  const bool seconds = !milliseconds && value.size() > 1 && value.back() == 's';
  if (!seconds && !milliseconds)
    throw std::invalid_argument(flag + " " + value + ": give the unit, e.g. 80ms or -0.08s");
  const auto [name, number] = SplitAssignment("=" + value, flag, milliseconds ? "ms" : "s");
  return milliseconds ? number : 1000.0 * number;
}

void AddDelay(Manipulations& m, const std::string& assignment) {
  const std::size_t eq = assignment.find('=');
  if (eq == std::string::npos)
    throw std::invalid_argument("--delay " + assignment + ": expected NAME=VALUE");
  const std::string name = assignment.substr(0, eq);
  try {
    m.delay_ms[name] = ParseDuration(assignment.substr(eq + 1), "--delay");
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("--delay " + assignment + ": give the unit, e.g. " + name +
                                "=80ms or " + name + "=-0.08s");
  }
  try {
    CheckChannel(name, "--delay");
  } catch (...) {
    m.delay_ms.erase(name);
    throw;
  }
}

void AddScale(Manipulations& m, const std::string& assignment) {
  const auto [name, value] = SplitAssignment(assignment, "--scale", "");
  CheckChannel(name, "--scale");
  m.scale[name] = value;
}

void AddFreeze(Manipulations& m, const std::string& parameter) {
  CheckChannel(parameter, "--freeze");
  m.freeze.push_back(parameter);
}

bool Manipulations::NeedsWholeTrack() const {
  for (const auto& [name, ms] : delay_ms)
    if (ms < 0 || IsOtherChannel(name)) return true;
  for (const auto& [name, factor] : scale)
    if (IsOtherChannel(name)) return true;
  return std::any_of(freeze.begin(), freeze.end(), IsOtherChannel);
}

std::string Manipulations::Describe() const {
  std::string out;
  const auto add = [&](const std::string& text) { out += (out.empty() ? "" : ", ") + text; };
  char text[96];
  for (const auto& [name, ms] : delay_ms) {
    std::snprintf(text, sizeof text, "%s %+.0f ms (%s)", name.c_str(), ms,
                  ms >= 0 ? "after the sound" : "before the sound");
    add(text);
  }
  for (const auto& [name, factor] : scale) {
    std::snprintf(text, sizeof text, "%s x%g", name.c_str(), factor);
    add(text);
  }
  for (const std::string& name : freeze) add(name + " frozen");
  return out.empty() ? "none" : out;
}

void internal::ManipulateSeries(const std::vector<double>& times, const std::vector<bool>& faces,
                                std::vector<double>& values, const Manipulations& m,
                                const std::string& channel, bool about_zero) {
  if (const auto it = m.delay_ms.find(channel); it != m.delay_ms.end() && it->second != 0) {
    // value(t) = original(t - delay), from the last face at or before that time; before the
    // first face the first's, after the last the last's.
    std::vector<std::pair<double, double>> original;
    for (std::size_t i = 0; i < values.size(); ++i)
      if (faces[i]) original.emplace_back(times[i], values[i]);
    const double delay = it->second / 1000.0;
    std::size_t j = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!faces[i] || original.empty()) continue;
      const double t = times[i] - delay;
      while (j + 1 < original.size() && original[j + 1].first <= t + 1e-9) ++j;
      values[i] = t < original.front().first ? original.front().second : original[j].second;
    }
  }
  // The mean a scale or a freeze acts about: 0 (the parameters: the model's mean), or the
  // series' own over its faces' finite values.
  double mean = 0.0;
  if (!about_zero) {
    int n = 0;
    for (std::size_t i = 0; i < values.size(); ++i)
      if (faces[i] && std::isfinite(values[i])) mean += values[i], ++n;
    if (n > 0) mean /= n;
  }
  if (const auto it = m.scale.find(channel); it != m.scale.end())
    for (double& v : values) v = mean + it->second * (v - mean);
  if (std::find(m.freeze.begin(), m.freeze.end(), channel) != m.freeze.end())
    for (double& v : values)
      if (std::isfinite(v)) v = mean;
}

void Manipulate(std::vector<ParamsRecord>& track, const Manipulations& m) {
  std::vector<double> times, values(track.size());
  std::vector<bool> faces;
  for (const ParamsRecord& r : track) {
    times.push_back(r.timestamp_s);
    faces.push_back(r.success);
  }
  for (int k = 0; k < kParameterCount; ++k) {
    for (std::size_t i = 0; i < track.size(); ++i) values[i] = track[i].parameters[k];
    internal::ManipulateSeries(times, faces, values, m, std::string(kParameterNames[k]), true);
    for (std::size_t i = 0; i < track.size(); ++i) track[i].parameters[k] = values[i];
  }
}

namespace {

AvatarControls MapRecord(const ParamsRecord& r, const articulatory::Parameters& p,
                         const AvatarMapping& m, const articulatory::HeadPose& reference,
                         const AvatarControls& previous) {
  AvatarControls c;
  c.jaw_deg = m.jaw1.Apply(p[articulatory::kJaw1]);
  c.lip_rounding = m.lips1.Apply(p[articulatory::kLips1]);
  c.lip_closing = m.lips2.Apply(p[articulatory::kLips2]);
  c.upper_lip_raise = m.lips3.Apply(p[articulatory::kLips3]);
  c.brow_raise = m.eyebrow.Apply(p[articulatory::kEyebrow]);
  // Eyelids and tongue go across as measured (both are already in the avatar's units). A value
  // the frame did not give (its crop failed; an older table without the columns) holds the last
  // one. tongue_jh is not applied: the avatar's jaw rotation already carries the tongue.
  const auto measured = [](double value, double last) {
    return std::isfinite(value) ? value : last;
  };
  for (const auto& [lid, name] : Eyelids::kChannels)
    c.eyelid.*lid = measured(r.eyelid.*lid, previous.eyelid.*lid);
  const TongueShape shape = r.tongue.Shape(), last = previous.tongue.Shape();
  TongueShape held;
  for (const auto& [member, name] : TongueShape::kChannels)
    held.*member = measured(shape.*member, last.*member);
  c.tongue = Tongue::Of(0.0, held);
  c.head = HeadMotionAbout(r.pose, reference, m.head_rotation, m.head_translation);
  return c;
}

}  // namespace

ParameterManipulator::ParameterManipulator(const Manipulations& manipulations)
    : manipulations_(manipulations), history_(kParameterCount) {
  if (manipulations.NeedsWholeTrack())
    throw std::invalid_argument(
        "a negative --delay and manipulations of the eyelids, tongue or head rotation need the "
        "whole track, not a stream frame by frame");
}

articulatory::Parameters ParameterManipulator::Next(double timestamp_s,
                                                    const articulatory::Parameters& parameters) {
  articulatory::Parameters p = parameters;
  for (int k = 0; k < kParameterCount; ++k) {
    const std::string name(kParameterNames[k]);
    if (const auto it = manipulations_.delay_ms.find(name);
        it != manipulations_.delay_ms.end() && it->second > 0) {
      auto& h = history_[static_cast<std::size_t>(k)];
      h.emplace_back(timestamp_s, p[k]);
      const double t = timestamp_s - it->second / 1000.0;
      // The last value at or before t; keep one entry at or before t for the next frames.
      std::size_t j = 0;
      while (j + 1 < h.size() && h[j + 1].first <= t + 1e-9) ++j;
      p[k] = h[j].second;
      h.erase(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(j));
    }
    if (const auto it = manipulations_.scale.find(name); it != manipulations_.scale.end())
      p[k] *= it->second;
    if (std::find(manipulations_.freeze.begin(), manipulations_.freeze.end(), name) !=
        manipulations_.freeze.end())
      p[k] = 0.0;
  }
  return p;
}

articulatory::HeadPose MeanHeadPosition(const std::vector<ParamsRecord>& track) {
  articulatory::HeadPose mean;
  mean.tx_mm = mean.ty_mm = mean.tz_mm = 0.0;
  int faces = 0;
  for (const ParamsRecord& r : track)
    if (r.success) {
      mean.tx_mm += r.pose.tx_mm;
      mean.ty_mm += r.pose.ty_mm;
      mean.tz_mm += r.pose.tz_mm;
      ++faces;
    }
  if (faces > 0) mean.tx_mm /= faces, mean.ty_mm /= faces, mean.tz_mm /= faces;
  return mean;
}

HeadMotion HeadMotionAbout(const articulatory::HeadPose& pose,
                           const articulatory::HeadPose& reference, double rotation_gain,
                           double translation_gain) {
  HeadMotion head;
  head.rx = rotation_gain * pose.rx_rad;
  head.ry = rotation_gain * pose.ry_rad;
  head.rz = rotation_gain * pose.rz_rad;
  head.tx = translation_gain * (pose.tx_mm - reference.tx_mm);
  head.ty = translation_gain * (pose.ty_mm - reference.ty_mm);
  head.tz = translation_gain * (pose.tz_mm - reference.tz_mm);
  return head;
}

ControlStream::ControlStream(const AvatarMapping& mapping, const Manipulations& manipulations)
    : mapping_(mapping), manipulator_(manipulations) {}

AvatarControls ControlStream::Next(const ParamsRecord& r) {
  if (!r.success) return last_;
  if (!have_reference_) {
    reference_ = r.pose;
    have_reference_ = true;
  }
  const articulatory::Parameters p = manipulator_.Next(r.timestamp_s, r.parameters);
  last_ = MapRecord(r, p, mapping_, reference_, last_);
  return last_;
}

std::vector<AvatarControls> ControlsForTrack(const std::vector<ParamsRecord>& track,
                                             const AvatarMapping& mapping) {
  // The avatar moves about its own centre as the speaker moves about theirs.
  const articulatory::HeadPose mean = MeanHeadPosition(track);
  std::vector<AvatarControls> controls;
  controls.reserve(track.size());
  AvatarControls last;
  for (const ParamsRecord& r : track) {
    if (r.success) last = MapRecord(r, r.parameters, mapping, mean, last);
    controls.push_back(last);
  }
  return controls;
}

}  // namespace avp::avatar

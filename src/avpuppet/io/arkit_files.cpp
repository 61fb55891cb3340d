#include "avpuppet/io/arkit_files.h"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "avpuppet/io/text_util.h"

namespace avp::io {

using internal::AppendFixed;
using internal::AppendInt;
using B = Blendshape;

// clang-format off
const std::array<Blendshape, kBlendshapeCount> kLiveLinkFaceOrder = {
    B::kEyeBlinkLeft, B::kEyeLookDownLeft, B::kEyeLookInLeft, B::kEyeLookOutLeft,
    B::kEyeLookUpLeft, B::kEyeSquintLeft, B::kEyeWideLeft,
    B::kEyeBlinkRight, B::kEyeLookDownRight, B::kEyeLookInRight, B::kEyeLookOutRight,
    B::kEyeLookUpRight, B::kEyeSquintRight, B::kEyeWideRight,
    B::kJawForward, B::kJawRight, B::kJawLeft, B::kJawOpen,
    B::kMouthClose, B::kMouthFunnel, B::kMouthPucker, B::kMouthRight, B::kMouthLeft,
    B::kMouthSmileLeft, B::kMouthSmileRight, B::kMouthFrownLeft, B::kMouthFrownRight,
    B::kMouthDimpleLeft, B::kMouthDimpleRight, B::kMouthStretchLeft, B::kMouthStretchRight,
    B::kMouthRollLower, B::kMouthRollUpper, B::kMouthShrugLower, B::kMouthShrugUpper,
    B::kMouthPressLeft, B::kMouthPressRight, B::kMouthLowerDownLeft, B::kMouthLowerDownRight,
    B::kMouthUpperUpLeft, B::kMouthUpperUpRight,
    B::kBrowDownLeft, B::kBrowDownRight, B::kBrowInnerUp, B::kBrowOuterUpLeft,
    B::kBrowOuterUpRight,
    B::kCheekPuff, B::kCheekSquintLeft, B::kCheekSquintRight,
    B::kNoseSneerLeft, B::kNoseSneerRight,
    B::kTongueOut,
};
// clang-format on

std::string CapitalisedBlendshapeName(Blendshape b) {
  std::string name(BlendshapeName(b));
  name[0] = static_cast<char>(name[0] - 'a' + 'A');
  return name;
}

namespace {

constexpr int kDecimals = 6;

// `value` (>= 0) with leading zeros to `width` digits.
void AppendPadded(std::string& out, long long value, int width) {
  for (long long limit = 10; --width > 0; limit *= 10)
    if (value < limit) out += '0';
  AppendInt(out, value);
}

// "name":value,... for a JSON object's members.
void AppendMembers(std::string& out,
                   std::initializer_list<std::pair<std::string_view, double>> members) {
  bool first = true;
  for (const auto& [name, value] : members) {
    if (!first) out += ',';
    first = false;
    out += '"';
    out += name;
    out += "\":";
    AppendFixed(out, value, kDecimals);
  }
}

}  // namespace

std::string LiveLinkTimecode(double time_s, double fps) {
  if (!(fps > 0) || !(time_s >= 0))
    throw std::invalid_argument("LiveLinkTimecode: bad time or fps");
  const long long rate = std::max(1LL, std::llround(fps));
  // A hair above the frame so that 0.04 s at 25 fps is frame 1, not 0.999...
  const double frames = time_s * fps + 1e-6;
  const long long whole = static_cast<long long>(std::floor(frames));
  const long long thousandths = std::min(999LL, static_cast<long long>((frames - whole) * 1000));
  const long long seconds = whole / rate;
  std::string out;
  AppendPadded(out, seconds / 3600, 2);
  out += ':';
  AppendPadded(out, seconds / 60 % 60, 2);
  out += ':';
  AppendPadded(out, seconds % 60, 2);
  out += ':';
  AppendPadded(out, whole % rate, 2);
  out += '.';
  AppendPadded(out, thousandths, 3);
  return out;
}

LiveLinkFaceCsvWriter::LiveLinkFaceCsvWriter(std::filesystem::path path, double fps)
    : file_(std::move(path)), fps_(fps) {
  if (!(fps > 0)) throw std::invalid_argument("Live Link Face CSV: the frame rate must be > 0");
  std::string header = "Timecode,BlendShapeCount";
  for (const Blendshape b : kLiveLinkFaceOrder) header += "," + CapitalisedBlendshapeName(b);
  for (const char* name : kLiveLinkFaceAngleColumns) header += std::string(",") + name;
  file_.Write(header + "\n");
}

void LiveLinkFaceCsvWriter::Write(double time_s, const FaceState& s) {
  row_ = LiveLinkTimecode(time_s, fps_);
  row_ += ',';
  AppendInt(row_, kBlendshapeCount + static_cast<long long>(kLiveLinkFaceAngleColumns.size()));
  const auto cell = [&](double value) {
    row_ += ',';
    AppendFixed(row_, value, kDecimals);
  };
  for (const Blendshape b : kLiveLinkFaceOrder) cell(s[b]);
  // Yaw, pitch, roll: our head's ry, rx, rz; an eye has no roll.
  for (const double v : {s.head.ry, s.head.rx, s.head.rz, s.left_eye.yaw, s.left_eye.pitch, 0.0,
                         s.right_eye.yaw, s.right_eye.pitch, 0.0})
    cell(v);
  row_ += '\n';
  file_.Write(row_);
}

void FaceStateJsonlWriter::Write(long long frame, double time_s, bool face, const FaceState& s) {
  std::string& o = line_;
  o = "{\"frame\":";
  AppendInt(o, frame);
  o += ',';
  AppendMembers(o, {{"time", time_s}});
  o += face ? ",\"face\":true" : ",\"face\":false";
  o += ",\"blendshapes\":{";
  for (int i = 0; i < kBlendshapeCount; ++i) {
    if (i > 0) o += ',';
    AppendMembers(o, {{kBlendshapeNames[static_cast<std::size_t>(i)],
                       s.blendshapes[static_cast<std::size_t>(i)]}});
  }
  const HeadMotion& h = s.head;
  o += "},\"head\":{";
  AppendMembers(
      o, {{"pitch", h.rx}, {"yaw", h.ry}, {"roll", h.rz}, {"x", h.tx}, {"y", h.ty}, {"z", h.tz}});
  o += "},\"gaze\":{\"left\":{";
  AppendMembers(o, {{"yaw", s.left_eye.yaw}, {"pitch", s.left_eye.pitch}});
  o += "},\"right\":{";
  AppendMembers(o, {{"yaw", s.right_eye.yaw}, {"pitch", s.right_eye.pitch}});
  o += "}},\"tongue\":{";
  const Tongue& t = s.tongue;
  AppendMembers(o, {{"jh", t.jh}, {"tb", t.tb}, {"td", t.td}, {"ttv", t.ttv}, {"tth", t.tth}});
  o += "}}\n";
  file_.Write(o);
}

}  // namespace avp::io

#include "avpuppet/live/vmc_messages.h"

#include <algorithm>
#include <cmath>

#include "avpuppet/io/arkit_files.h"

namespace avp::live {
namespace {

double Clamp01(double v) { return std::clamp(v, 0.0, 1.0); }

Quaternion Multiply(const Quaternion& a, const Quaternion& b) {
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

// The rotation by `angle` radians about a coordinate axis (0 x, 1 y, 2 z), right-hand rule.
Quaternion AboutAxis(int axis, double angle) {
  Quaternion q{0.0, 0.0, 0.0, std::cos(angle / 2)};
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = std::sin(angle / 2);
  return q;
}

OscMessage BlendValue(std::string name, double value) {
  return {"/VMC/Ext/Blend/Val", {std::move(name), static_cast<float>(value)}};
}

}  // namespace

UnityPose HeadInUnity(const HeadMotion& head) {
  // camera_from_head = Rx Ry Rz, whose components are also Unity's (see the header).
  Quaternion q =
      Multiply(Multiply(AboutAxis(0, head.rx), AboutAxis(1, head.ry)), AboutAxis(2, head.rz));
  if (q.w < 0) q = {-q.x, -q.y, -q.z, -q.w};
  constexpr double kMetresPerMm = 0.001;
  return {{-head.tx * kMetresPerMm, -head.ty * kMetresPerMm, -head.tz * kMetresPerMm}, q};
}

VrmPresets VrmPresetsOf(const FaceState& s) {
  using B = Blendshape;
  const double open = Clamp01(s[B::kJawOpen] - s[B::kMouthClose]);
  const double round = Clamp01(std::max(s[B::kMouthPucker], s[B::kMouthFunnel]));
  const double spread = Clamp01((s[B::kMouthStretchLeft] + s[B::kMouthStretchRight] +
                                 s[B::kMouthSmileLeft] + s[B::kMouthSmileRight]) /
                                2.0);
  VrmPresets p;
  p.a = open * (1 - round) * (1 - spread);
  p.e = open * (1 - round) * spread;
  p.o = open * round;
  p.i = (1 - open) * (1 - round) * spread;
  p.u = (1 - open) * round;
  p.blink_l = Clamp01(s[B::kEyeBlinkLeft]);
  p.blink_r = Clamp01(s[B::kEyeBlinkRight]);
  return p;
}

std::vector<OscMessage> VmcMessages(const FaceState& state, double time_s) {
  std::vector<OscMessage> m;
  m.reserve(kVmcMessagesPerFrame);
  for (int i = 0; i < kBlendshapeCount; ++i)
    m.push_back(BlendValue(io::CapitalisedBlendshapeName(static_cast<Blendshape>(i)),
                           Clamp01(state.blendshapes[static_cast<std::size_t>(i)])));
  const VrmPresets p = VrmPresetsOf(state);
  for (const auto& [name, value] : {std::pair<const char*, double>{"A", p.a},
                                    {"I", p.i},
                                    {"U", p.u},
                                    {"E", p.e},
                                    {"O", p.o},
                                    {"Blink_L", p.blink_l},
                                    {"Blink_R", p.blink_r}})
    m.push_back(BlendValue(name, value));
  m.push_back({"/VMC/Ext/Blend/Apply", {}});
  const UnityPose head = HeadInUnity(state.head);
  const auto f = [](double v) { return OscArgument(static_cast<float>(v)); };
  m.push_back({"/VMC/Ext/Bone/Pos",
               {std::string("Head"), f(head.position.x), f(head.position.y), f(head.position.z),
                f(head.rotation.x), f(head.rotation.y), f(head.rotation.z), f(head.rotation.w)}});
  m.push_back({"/VMC/Ext/OK", {1}});
  m.push_back({"/VMC/Ext/T", {static_cast<float>(time_s)}});
  return m;
}

std::vector<OscMessage> PlainOscMessages(const FaceState& s, double time_s) {
  std::vector<OscMessage> m;
  m.reserve(kPlainOscMessagesPerFrame);
  const auto f = [](double v) { return OscArgument(static_cast<float>(v)); };
  for (int i = 0; i < kBlendshapeCount; ++i) {
    const auto b = static_cast<std::size_t>(i);
    m.push_back({"/avp/blend", {std::string(kBlendshapeNames[b]), f(s.blendshapes[b])}});
  }
  const HeadMotion& h = s.head;
  m.push_back({"/avp/head", {f(h.rx), f(h.ry), f(h.rz), f(h.tx), f(h.ty), f(h.tz)}});
  m.push_back({"/avp/gaze",
               {f(s.left_eye.yaw), f(s.left_eye.pitch), f(s.right_eye.yaw), f(s.right_eye.pitch)}});
  const Tongue& t = s.tongue;
  m.push_back({"/avp/tongue", {f(t.jh), f(t.tb), f(t.td), f(t.ttv), f(t.tth)}});
  m.push_back({"/avp/time", {f(time_s)}});
  return m;
}

}  // namespace avp::live

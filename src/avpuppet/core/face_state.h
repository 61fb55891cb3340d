// The avatar-independent face state: what every avatar is driven with, whatever its rig.
//
// - Expression: the 52 ARKit blendshape coefficients, 0 (neutral) .. 1 (full), under the names
//   Apple's ARKit, MediaPipe's Face Landmarker, Live Link Face, VSeeFace's "Perfect Sync" and
//   Ready Player Me share. "Left" and "Right" are the subject's own (ARKit's convention: the
//   subject's left eye is on the image's right in an unmirrored camera picture), as for Eyelids.
//   mouthClose is ARKit's corrective for jawOpen: the lips meet when mouthClose == jawOpen.
// - Head: rotation and translation of the head about its rest pose (HeadMotion).
// - Gaze: each eye's rotation from looking straight ahead.
// - Tongue: Badin's five parameters (core/face_controls.h), which ARKit has no names for.
//
// A parameter table writes the expression as columns named by kBlendshapeNames.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "avpuppet/core/face_controls.h"

namespace avp {

// In ARKit's names, alphabetical order (MediaPipe's order, without its "_neutral").
// clang-format off
enum class Blendshape : int {
  kBrowDownLeft, kBrowDownRight, kBrowInnerUp, kBrowOuterUpLeft, kBrowOuterUpRight,
  kCheekPuff, kCheekSquintLeft, kCheekSquintRight,
  kEyeBlinkLeft, kEyeBlinkRight, kEyeLookDownLeft, kEyeLookDownRight, kEyeLookInLeft,
  kEyeLookInRight, kEyeLookOutLeft, kEyeLookOutRight, kEyeLookUpLeft, kEyeLookUpRight,
  kEyeSquintLeft, kEyeSquintRight, kEyeWideLeft, kEyeWideRight,
  kJawForward, kJawLeft, kJawOpen, kJawRight,
  kMouthClose, kMouthDimpleLeft, kMouthDimpleRight, kMouthFrownLeft, kMouthFrownRight,
  kMouthFunnel, kMouthLeft, kMouthLowerDownLeft, kMouthLowerDownRight, kMouthPressLeft,
  kMouthPressRight, kMouthPucker, kMouthRight, kMouthRollLower, kMouthRollUpper,
  kMouthShrugLower, kMouthShrugUpper, kMouthSmileLeft, kMouthSmileRight, kMouthStretchLeft,
  kMouthStretchRight, kMouthUpperUpLeft, kMouthUpperUpRight,
  kNoseSneerLeft, kNoseSneerRight,
  kTongueOut,
};
// clang-format on
inline constexpr int kBlendshapeCount = 52;

inline constexpr std::array<std::string_view, kBlendshapeCount> kBlendshapeNames = {
    "browDownLeft",      "browDownRight",      "browInnerUp",         "browOuterUpLeft",
    "browOuterUpRight",  "cheekPuff",          "cheekSquintLeft",     "cheekSquintRight",
    "eyeBlinkLeft",      "eyeBlinkRight",      "eyeLookDownLeft",     "eyeLookDownRight",
    "eyeLookInLeft",     "eyeLookInRight",     "eyeLookOutLeft",      "eyeLookOutRight",
    "eyeLookUpLeft",     "eyeLookUpRight",     "eyeSquintLeft",       "eyeSquintRight",
    "eyeWideLeft",       "eyeWideRight",       "jawForward",          "jawLeft",
    "jawOpen",           "jawRight",           "mouthClose",          "mouthDimpleLeft",
    "mouthDimpleRight",  "mouthFrownLeft",     "mouthFrownRight",     "mouthFunnel",
    "mouthLeft",         "mouthLowerDownLeft", "mouthLowerDownRight", "mouthPressLeft",
    "mouthPressRight",   "mouthPucker",        "mouthRight",          "mouthRollLower",
    "mouthRollUpper",    "mouthShrugLower",    "mouthShrugUpper",     "mouthSmileLeft",
    "mouthSmileRight",   "mouthStretchLeft",   "mouthStretchRight",   "mouthUpperUpLeft",
    "mouthUpperUpRight", "noseSneerLeft",      "noseSneerRight",      "tongueOut",
};

constexpr std::string_view BlendshapeName(Blendshape b) {
  return kBlendshapeNames[static_cast<std::size_t>(b)];
}

// The blendshape with ARKit name `name` (exact, case-sensitive), if any.
constexpr std::optional<Blendshape> FindBlendshape(std::string_view name) {
  for (int i = 0; i < kBlendshapeCount; ++i)
    if (kBlendshapeNames[static_cast<std::size_t>(i)] == name) return static_cast<Blendshape>(i);
  return std::nullopt;
}

// Head movement about the rest pose, in OpenFace's camera axes as the params table has them:
// radians pitch (nodding down +), yaw, roll; millimetres.
struct HeadMotion {
  double rx = 0.0, ry = 0.0, rz = 0.0;
  double tx = 0.0, ty = 0.0, tz = 0.0;
  friend bool operator==(const HeadMotion&, const HeadMotion&) = default;
};

// An eye's rotation from looking straight ahead, radians: yaw + towards the subject's left,
// pitch + up.
struct Gaze {
  double yaw = 0.0, pitch = 0.0;
  friend bool operator==(const Gaze&, const Gaze&) = default;
};

struct FaceState {
  std::array<double, kBlendshapeCount> blendshapes{};  // 0..1, index by Blendshape
  HeadMotion head;
  Gaze left_eye, right_eye;  // the subject's own left and right eye
  Tongue tongue;

  double& operator[](Blendshape b) { return blendshapes[static_cast<std::size_t>(b)]; }
  double operator[](Blendshape b) const { return blendshapes[static_cast<std::size_t>(b)]; }
  friend bool operator==(const FaceState&, const FaceState&) = default;
};

}  // namespace avp

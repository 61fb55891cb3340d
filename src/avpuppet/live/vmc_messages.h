// The face state (core/face_state.h) as OSC messages for the avatar programs that listen for
// them: the VMC protocol (Virtual Motion Capture's, which VSeeFace, VMagicMirror, VNyan and
// Warudo receive) and a plain OSC scheme of our own. Pure functions, no sockets: OscSender
// (osc_sender.h) sends what they return, one bundle per frame.
//
// One VMC frame (VmcMessages), 63 messages, in this order:
//   /VMC/Ext/Blend/Val  s f   x 52: each ARKit blendshape under its "Perfect Sync" name
//                             (io::CapitalisedBlendshapeName: "EyeBlinkLeft" ... "TongueOut"), 0..1
//   /VMC/Ext/Blend/Val  s f   x 7: the VRM presets A I U E O Blink_L Blink_R (VrmPresetsOf)
//   /VMC/Ext/Blend/Apply      the receiver applies the values above at once
//   /VMC/Ext/Bone/Pos   s f f f f f f f: "Head", position x y z (m), rotation qx qy qz qw
//                             (HeadInUnity)
//   /VMC/Ext/OK         i     1: an avatar is loaded and tracking
//   /VMC/Ext/T          f     the frame's time, seconds
//
// Axes. VMC carries Unity's frame: left-handed, x the avatar's right, y up, z the avatar's
// forward (towards the camera for an avatar facing it). Our head motion is in OpenFace's camera
// frame (right-handed: x the image's right, y down, z away from the camera) with camera_from_head
// = Rx(rx) Ry(ry) Rz(rz). For a face looking into the camera the two frames are each other's
// point reflection (x, y and z all reversed: unity = -camera), and a rotation conjugated by -I is
// itself, so the rotation matrix, hence the quaternion, has the same components in both: a nod
// down is +x in Unity (its forward tips down), a turn to the subject's right +y, a roll that turns
// the face clockwise in the camera's picture +z. The position is the head's movement about its
// rest, -t in metres.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "avpuppet/core/face_state.h"

namespace avp::live {

inline constexpr int kDefaultVmcPort = 39539;

// One OSC argument: int32 (i), float32 (f) or string (s).
using OscArgument = std::variant<int, float, std::string>;

struct OscMessage {
  std::string address;
  std::vector<OscArgument> args;
};

// A unit quaternion, Unity's component order.
struct Quaternion {
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
};

struct Vector3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

// The head bone's pose in Unity's frame (see the top of this file): metres and a unit
// quaternion with w >= 0.
struct UnityPose {
  Vector3 position;
  Quaternion rotation;
};
UnityPose HeadInUnity(const HeadMotion& head);

// The VRM 0.x expression presets a VRM avatar without Perfect Sync clips moves its mouth and
// eyes with, from the ARKit weights (each 0..1):
//   open   = clamp(jawOpen - mouthClose)             how far the lips are apart
//   round  = max(mouthPucker, mouthFunnel)
//   spread = clamp(mean of mouthStretchLeft/Right and mouthSmileLeft/Right, doubled)
//   A = open (1 - round) (1 - spread)     E = open (1 - round) spread     O = open round
//   I = (1 - open) (1 - round) spread     U = (1 - open) round
//   Blink_L = eyeBlinkLeft, Blink_R = eyeBlinkRight (VRM's L and R are the avatar's own, as ours)
// The vowels are a bilinear split of (open, round, spread), so they add up to at most 1 and a
// receiver that adds their shapes never doubles the mouth: shut lips give none, a wide open jaw
// A, open rounded lips O.
struct VrmPresets {
  double a = 0.0, i = 0.0, u = 0.0, e = 0.0, o = 0.0;
  double blink_l = 0.0, blink_r = 0.0;
};
VrmPresets VrmPresetsOf(const FaceState& state);

// One VMC frame, in the order at the top of this file.
std::vector<OscMessage> VmcMessages(const FaceState& state, double time_s);
inline constexpr int kVmcMessagesPerFrame = 52 + 7 + 4;

// The plain scheme (`live --osc`): every value of the face state in our names and units, for a
// receiver of one's own (Pure Data, Max, TouchDesigner, a script), one frame of 56 messages:
//   /avp/blend   s f          x 52: the ARKit name as kBlendshapeNames spells it, 0..1
//   /avp/head    f f f f f f  pitch yaw roll (rad), x y z (mm): HeadMotion, OpenFace's camera axes
//   /avp/gaze    f f f f      the left eye's yaw and pitch, the right eye's (rad)
//   /avp/tongue  f f f f f    Badin's jh tb td ttv tth
//   /avp/time    f            the frame's time, seconds
std::vector<OscMessage> PlainOscMessages(const FaceState& state, double time_s);
inline constexpr int kPlainOscMessagesPerFrame = 52 + 4;
inline constexpr int kDefaultOscPort = 9000;

}  // namespace avp::live

// The face state (core/face_state.h) as the files the ARKit avatar tools read: a CSV in the
// layout of Epic's Live Link Face app (what Unreal's, Blender's and Maya's Live Link Face
// importers take) and JSON lines, one object per frame, with everything the face state holds.
// docs/formats.md describes both for their readers.
//
// Live Link Face CSV: the header
//   Timecode,BlendShapeCount,EyeBlinkLeft,EyeLookDownLeft,...,TongueOut,
//   HeadYaw,HeadPitch,HeadRoll,LeftEyeYaw,LeftEyePitch,LeftEyeRoll,RightEyeYaw,RightEyePitch,
//   RightEyeRoll
// (the 52 ARKit names capitalised, in the app's order, kLiveLinkFaceOrder), then one row per
// frame: the timecode HH:MM:SS:FF.mmm (LiveLinkTimecode), the count of the values after it (61,
// as the app writes), the weights 0..1 with 6 decimals, the head's and eyes' angles in radians.
//
// Both writers write under a temporary name and rename on Commit(): destroyed without it (an
// error, Ctrl-C) they leave nothing (core/atomic_file.h).
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/core/face_state.h"

namespace avp::io {

// The name with its first letter capitalised ("eyeBlinkLeft" -> "EyeBlinkLeft"): how Live Link
// Face's CSV and VSeeFace's "Perfect Sync" blendshape clips spell the ARKit names.
std::string CapitalisedBlendshapeName(Blendshape b);

// Live Link Face's blendshape columns, left to right: the eyes (left, then right), jaw, mouth,
// brows, cheeks, nose, tongue.
extern const std::array<Blendshape, kBlendshapeCount> kLiveLinkFaceOrder;

// The angle columns after the blendshapes, as Live Link Face names them.
inline constexpr std::array<const char*, 9> kLiveLinkFaceAngleColumns = {
    "HeadYaw",     "HeadPitch",   "HeadRoll",      "LeftEyeYaw",  "LeftEyePitch",
    "LeftEyeRoll", "RightEyeYaw", "RightEyePitch", "RightEyeRoll"};

// "HH:MM:SS:FF.mmm" for `time_s` at `fps` frames per second (SMPTE non-drop-frame at the
// nearest whole rate: 29.97 counts frames 0..29): FF the frame within the second, mmm the
// thousandths of a frame past it. Requires time_s >= 0 and fps > 0.
std::string LiveLinkTimecode(double time_s, double fps);

// One row per frame, the header first (written by the constructor).
class LiveLinkFaceCsvWriter {
 public:
  // Throws std::runtime_error naming `path` if it cannot be created; std::invalid_argument
  // unless fps > 0.
  LiveLinkFaceCsvWriter(std::filesystem::path path, double fps);
  // `time_s`: the frame's time from the start of the video (>= 0).
  void Write(double time_s, const FaceState& state);
  void Commit() { file_.Commit(); }

 private:
  AtomicFileWriter file_;
  double fps_;
  std::string row_;
};

// One JSON object per line and frame:
//   {"frame":0,"time":0.000000,"face":true,
//    "blendshapes":{"browDownLeft":0.000000,...,"tongueOut":0.000000},
//    "head":{"pitch":..,"yaw":..,"roll":..,"x":..,"y":..,"z":..},
//    "gaze":{"left":{"yaw":..,"pitch":..},"right":{"yaw":..,"pitch":..}},
//    "tongue":{"jh":..,"tb":..,"td":..,"ttv":..,"tth":..}}
// blendshapes by ARKit name in kBlendshapeNames' order (0..1); head: HeadMotion (radians about
// OpenFace's camera axes, millimetres about the rest position); gaze in radians; tongue in
// Badin's units (tongue_jh: SD).
class FaceStateJsonlWriter {
 public:
  explicit FaceStateJsonlWriter(std::filesystem::path path) : file_(std::move(path)) {}
  // `face`: the frame had a face (false: the state is what the mapping holds without one).
  void Write(long long frame, double time_s, bool face, const FaceState& state);
  void Commit() { file_.Commit(); }

 private:
  AtomicFileWriter file_;
  std::string line_;
};

}  // namespace avp::io

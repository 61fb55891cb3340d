#include "avpuppet/live/face_loss.h"

#include <algorithm>

namespace avp::live {
namespace {

double Mix(double a, double b, double t) { return a + t * (b - a); }

}  // namespace

FaceState Blend(const FaceState& a, const FaceState& b, double t) {
  FaceState out;
  for (int i = 0; i < kBlendshapeCount; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.blendshapes[k] = Mix(a.blendshapes[k], b.blendshapes[k], t);
  }
  out.head = {Mix(a.head.rx, b.head.rx, t), Mix(a.head.ry, b.head.ry, t),
              Mix(a.head.rz, b.head.rz, t), Mix(a.head.tx, b.head.tx, t),
              Mix(a.head.ty, b.head.ty, t), Mix(a.head.tz, b.head.tz, t)};
  out.left_eye = {Mix(a.left_eye.yaw, b.left_eye.yaw, t),
                  Mix(a.left_eye.pitch, b.left_eye.pitch, t)};
  out.right_eye = {Mix(a.right_eye.yaw, b.right_eye.yaw, t),
                   Mix(a.right_eye.pitch, b.right_eye.pitch, t)};
  out.tongue = {Mix(a.tongue.jh, b.tongue.jh, t), Mix(a.tongue.tb, b.tongue.tb, t),
                Mix(a.tongue.td, b.tongue.td, t), Mix(a.tongue.ttv, b.tongue.ttv, t),
                Mix(a.tongue.tth, b.tongue.tth, t)};
  return out;
}

FaceState FaceLoss::Next(double time_s, const std::optional<FaceState>& measured) {
  if (measured) {
    if (lost_since_) {  // back: ease from what is shown
      lost_since_.reset();
      found_since_ = time_s;
      at_return_ = shown_;
    }
    if (found_since_) {
      const double t = options_.return_s > 0 ? (time_s - *found_since_) / options_.return_s : 1.0;
      if (t >= 1.0) {
        found_since_.reset();
        shown_ = *measured;
      } else {
        shown_ = Blend(at_return_, *measured, std::clamp(t, 0.0, 1.0));
      }
    } else {
      shown_ = *measured;
    }
    return shown_;
  }
  if (!lost_since_) {
    lost_since_ = time_s;
    found_since_.reset();
    at_loss_ = shown_;
  }
  const double into_ease = time_s - *lost_since_ - options_.hold_s;
  if (into_ease <= 0) return shown_ = at_loss_;
  const double t = options_.ease_s > 0 ? into_ease / options_.ease_s : 1.0;
  shown_ = Blend(at_loss_, FaceState{}, std::clamp(t, 0.0, 1.0));
  return shown_;
}

}  // namespace avp::live

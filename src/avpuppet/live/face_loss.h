// What the avatar does when the face leaves the picture (live, issue 17): it holds the last
// face state for a moment, as a person who looks away for a blink of time would stay as they
// were, then eases to the neutral face (FaceState{}: every blendshape 0, the head at rest,
// looking ahead, the tongue at rest), and when the face comes back it eases from wherever it
// is to the measured state, so the avatar never jumps.
#pragma once

#include <optional>

#include "avpuppet/core/face_state.h"

namespace avp::live {

// a + t (b - a), component by component; t in [0, 1].
FaceState Blend(const FaceState& a, const FaceState& b, double t);

struct FaceLossOptions {
  double hold_s = 0.5;    // the last state is held this long after the face is lost
  double ease_s = 1.0;    // then eases to neutral over this long
  double return_s = 0.2;  // a face found again takes over over this long
};

class FaceLoss {
 public:
  explicit FaceLoss(const FaceLossOptions& options = {}) : options_(options) {}

  // The state to show at `time_s` (increasing): `measured` when there is a face, nullopt for a
  // frame without one.
  FaceState Next(double time_s, const std::optional<FaceState>& measured);
  // Whether the last call's frame was without a face (held or easing).
  bool lost() const { return lost_since_.has_value(); }

 private:
  FaceLossOptions options_;
  FaceState shown_;                    // what the last call returned
  FaceState at_loss_;                  // shown when the face was lost
  std::optional<double> lost_since_;   // the time the face was lost
  std::optional<double> found_since_;  // the time it came back (easing back)
  FaceState at_return_;                // shown when it came back
};

}  // namespace avp::live

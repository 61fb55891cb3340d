// A synthetic talking face for tests: a plausible 68-point iBUG face whose jaw, lips and brows
// move by known amounts, so a model trained on it can be checked against the truth.
#pragma once

#include <random>
#include <vector>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/head_pose.h"
#include "avpuppet/core/types.h"

namespace avp::articulatory::testing {

// The true articulation, in head units (outer eye corners 100 apart): how far the chin drops,
// the lip corners move in, the lower lip rises, the upper lip rises, the brows rise.
struct TrueArticulation {
  double jaw_drop = 0.0;
  double rounding = 0.0;
  double lower_lip_raise = 0.0;
  double upper_lip_raise = 0.0;
  double brow_raise = 0.0;
};

// The face at rest, head frame: outer eye corners at (-50, -15) and (50, -15), y down.
Shape68 NeutralFace();
Shape68 Articulate(const TrueArticulation& articulation);

// Depth of each point in head units, negative towards the camera (the nose tip 39 units in front
// of the outer eye corners, the jaw angles behind them), for out-of-plane rotation.
double PointDepth(int index);

struct SyntheticFrame {
  TrueArticulation truth;
  double yaw = 0.0, pitch = 0.0;  // radians, camera axes: positive pitch nods down
  Similarity2 head_to_image;
  Shape68 observed;  // image pixels: articulated, moved, plus noise
};

struct SyntheticOptions {
  int frames = 1500;
  double noise_px = 0.3;     // Gaussian, per coordinate
  bool rigid_motion = true;  // scale 1.5-2.5 px/unit, roll +-0.15 rad, drifting translation
  double rotation_sd = 0.0;  // SD of yaw and pitch, radians (orthographic projection)
  unsigned seed = 1;
};

// Independent smooth articulation tracks (sums of sinusoids with random phases, standard
// deviations about 6, 3, 2, 1.6 and 2 head units), posed and noised.
std::vector<SyntheticFrame> SyntheticSequence(const SyntheticOptions& options);

// The frames' observed shapes, in order.
std::vector<Shape68> Observed(const std::vector<SyntheticFrame>& frames);

// The articulation as the model's parameter signs read it (open, round, close, raise, raise).
Parameters TrueSigns(const TrueArticulation& articulation);

}  // namespace avp::articulatory::testing

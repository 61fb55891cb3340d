// The landmark-only eyelid estimate: how far the lid points have closed on the eye, against the
// speaker's open eye. It needs no training and no pixels, but a 68-point tracker sees a blink
// only as far as its lid points follow the lid (dlib's rarely close fully), so it serves as the
// fallback and as the automatic first label that a person corrects.
#pragma once

#include <vector>

#include "avpuppet/appearance/features.h"
#include "avpuppet/core/face_controls.h"
#include "avpuppet/core/types.h"

namespace avp::appearance {

// The lid opening of one eye, as a fraction of its width: the mean of the two upper-lower lid
// point distances over the corner-to-corner distance (about 0.3 open, 0 closed).
double EyeOpening(const Shape68& shape, Region eye);

// The upper and the lower lid's distance from the line through the eye's corners, each as a
// fraction of the eye's width (an open eye: about 0.2 and 0.1). A blink brings the upper lid
// down; a smile's cheeks push the lower lid up and leave the upper lid where it was. EyeOpening
// falls in both; the upper lid tells them apart (docs/measurements.md, "Blinks and smiles").
struct LidHeights {
  double upper = 0.0, lower = 0.0;
};
LidHeights LidHeightsOf(const Shape68& shape, Region eye);

// The speaker's open level for each eye: the median opening over frames, which blinks (a few
// percent of frames) barely move. An opening per eye, not a closure.
Eyelids OpenEyeReference(const std::vector<Shape68>& shapes);

// The member of Eyelids that holds `eye`'s value (kEyeLeft or kEyeRight).
double Eyelids::*EyelidOf(Region eye);

// Closure 0 (as open as the reference, or wider) .. 1 (lid points together).
double LandmarkClosure(double opening, double open_reference);

}  // namespace avp::appearance

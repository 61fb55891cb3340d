// Is there still a face in this box? The appearance test behind tracking's loss detection.
//
// FaceVerifier scores one expected face box with the same HOG + linear SVM filters as the
// detector (dlib's five frontal/turned filters), but only around that box: the region is cut
// out, scaled so the face is the size of the filters' window, and scanned at two scales over a
// small neighbourhood. That costs a fraction of a millisecond, against tens of milliseconds for
// a full-frame detection, so it can run on every tracked frame.
//
// Score: the best SVM margin among windows overlapping the box (IoU >= min_overlap); 0 is
// the detector's own decision threshold; ScoreToConfidence maps it to [0, 1].
//
// Thread safety: one thread at a time per instance.
#pragma once

#include <memory>
#include <string>

#include "avpuppet/core/types.h"

namespace avp::detection {

struct VerifierOptions {
  double context = 0.35;      // extra border around the box, as a fraction of its size
  double min_overlap = 0.35;  // IoU a window needs with the box to count
  double floor_score = -2.5;  // scores are clamped below at this (no window: this value)

  std::string Check() const;
};

class FaceVerifier {
 public:
  virtual ~FaceVerifier() = default;

  // The HOG verifier described above. Throws std::invalid_argument on bad options.
  static std::unique_ptr<FaceVerifier> Create(const VerifierOptions& options = {});

  // SVM margin of the best face window at `box` (landmark-model convention), >= floor_score.
  virtual double Score(const Image& image, const Box& box) = 0;
};

// Logistic map of a verifier score to [0, 1]: 0.5 at the detector's threshold (score 0),
// ~0.95 at +1.5, ~0.05 at -1.5.
double ScoreToConfidence(double score);

}  // namespace avp::detection

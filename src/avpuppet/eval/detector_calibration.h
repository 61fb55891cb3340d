// Measures how a detector's boxes relate to the landmark model's box convention, so boxes from
// any backend can be mapped to the one the landmark model expects (`avpuppet
// calibrate-detector`; the defaults in detection::HaarOptions come from it).
//
// The target for each annotated face is LandmarkTracker::BoxFromShape(truth): where the model
// itself would place the face. Each backend's raw boxes (no mapping applied) on those faces give
// per-face ratios (centre shift / box size, size ratio); the medians are the adjustment.
#pragma once

#include <functional>
#include <vector>

#include "avpuppet/core/geometry.h"
#include "avpuppet/eval/landmark_eval.h"

namespace avp::eval {

struct BackendCalibration {
  int matched = 0;            // faces the backend found
  BoxAdjustment adjustment;   // raw box -> landmark-model box (medians)
  double mean_iou_raw = 0.0;  // IoU with the target before and after the adjustment
  double mean_iou_adjusted = 0.0;
};

struct DetectorCalibration {
  int images = 0;
  BackendCalibration hog;
  BackendCalibration haar;
};

DetectorCalibration CalibrateDetector(
    const std::vector<LabelledImage>& images, const tracking::TrackingOptions& options,
    const std::function<void(int done, int total)>& progress = {});

}  // namespace avp::eval

// The cost of the articulatory stage next to the tracking it follows, measured in one process
// on the same clips: tracking frames per second (the baseline), model training time, and
// per-frame fits per second; and the appearance stage's eye and mouth features (crop + DCT of
// three regions), timed on the same frames as they are tracked, against cv::dct's full
// transform of the same patches.
#pragma once

#include <filesystem>
#include <vector>

#include "avpuppet/tracking/track_video.h"

namespace avp::eval {

struct ParamsBench {
  int frames = 0;          // tracked frames with a face
  double track_fps = 0.0;  // decode + track, all clips
  double train_seconds = 0.0;
  double fit_fps = 0.0;            // FitShape calls per second (fastest of the repeats)
  double features_fps = 0.0;       // ExtractFeatures (3 crops + partial DCTs) per second
  double partial_dct_per_s = 0.0;  // one eye patch's 15x15 block, PartialDct
  double opencv_dct_per_s = 0.0;   // the same patch through cv::dct (full transform, then cut)
};

ParamsBench BenchParams(const std::vector<std::filesystem::path>& clips,
                        const tracking::TrackingOptions& tracking, int repeats);

}  // namespace avp::eval

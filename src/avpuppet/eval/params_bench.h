// The cost of the articulatory stage next to the tracking it follows, measured in one process
// on the same clips: tracking frames per second (the baseline), model training time, and
// per-frame fits per second.
#pragma once

#include <filesystem>
#include <vector>

#include "avpuppet/tracking/track_video.h"

namespace avp::eval {

struct ParamsBench {
  int frames = 0;          // tracked frames with a face
  double track_fps = 0.0;  // decode + track, all clips
  double train_seconds = 0.0;
  double fit_fps = 0.0;  // FitShape calls per second (fastest of the repeats)
};

ParamsBench BenchParams(const std::vector<std::filesystem::path>& clips,
                        const tracking::TrackingOptions& tracking, int repeats);

}  // namespace avp::eval

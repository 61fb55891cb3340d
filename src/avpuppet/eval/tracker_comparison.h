// Two landmark trackers on the same speaker's clips: how closely they agree, and how steady each
// is where the face is still - the leading silence of GRID clips (the .align file's first
// "sil" segment), where any frame-to-frame movement of the landmarks is the tracker's jitter.
#pragma once

#include <filesystem>
#include <vector>

#include "avpuppet/core/pass_progress.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::eval {

struct TrackerComparison {
  int clips = 0;
  int frames = 0;          // with a face from both trackers
  double agreement = 0.0;  // mean NME between the two trackers' landmarks
  int still_frames = 0;    // frame pairs inside leading silences
  double jitter_a = 0.0;   // mean frame-to-frame landmark movement there, / outer eye corners
  double jitter_b = 0.0;
  double seconds_a = 0.0;  // tracking time over all clips
  double seconds_b = 0.0;
};

// `clips`: videos with a GRID .align beside them (same stem). `progress` sees the two tracking
// passes over each clip. Throws std::runtime_error naming a clip without its .align or that
// cannot be decoded.
TrackerComparison CompareTrackers(const std::vector<std::filesystem::path>& clips,
                                  const tracking::TrackingOptions& a,
                                  const tracking::TrackingOptions& b,
                                  const PassProgress& progress = {});

}  // namespace avp::eval

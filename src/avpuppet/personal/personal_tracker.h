// Personal trackers (the paper's speaker-specific tracker, without annotating thousands of
// frames by hand): track a speaker's videos with the generic tracker, keep the frames whose fit
// can be trusted, optionally replace their landmarks by the articulatory model's reconstruction
// (the paper's "gold standard": speech movements without the tracker's jitter), and train a
// landmark model on them - an Active Shape Model, or dlib's ERT with dlib's own trainer.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "avpuppet/tracking/track_video.h"

namespace avp::personal {

struct PersonalTrackerOptions {
  std::string backend = "asm";        // asm | ert
  tracking::TrackingOptions generic;  // labels the frames
  double min_confidence = 0.5;        // tracking confidence a frame needs
  // Frames whose articulatory-model residual is above median + outlier_z robust SDs are
  // tracking errors the model cannot explain: left out.
  double outlier_z = 4.0;
  bool denoise = true;    // labels = the articulatory model's reconstruction
  int max_frames = 2000;  // evenly spaced over the trusted frames
  double resample_fps = 0.0;
  std::function<void(const std::string&)> log;
};

struct PersonalTrackerResult {
  int frames = 0;   // decoded
  int faces = 0;    // tracked
  int trusted = 0;  // passed confidence and residual tests
  int used = 0;     // trained on
  double seconds = 0.0;
};

// Writes the model to `output` (ASM: avpuppet's .asm format; ERT: a dlib shape_predictor .dat),
// loadable with --tracker asm|ert --tracker-model output. Throws std::runtime_error for videos
// that cannot be read, or too few trusted frames (at least 50).
PersonalTrackerResult TrainPersonalTracker(const std::vector<std::string>& videos,
                                           const std::filesystem::path& output,
                                           const PersonalTrackerOptions& options);

}  // namespace avp::personal

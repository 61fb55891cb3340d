// Personal trackers (the paper's speaker-specific tracker, without annotating thousands of
// frames by hand): track a speaker's videos with the generic tracker, keep the frames whose fit
// can be trusted, optionally replace their landmarks by the articulatory model's reconstruction
// (the paper's "gold standard": speech movements without the tracker's jitter), and train a
// landmark model on them - an Active Shape Model, or dlib's ERT with dlib's own trainer. Frames a
// person has checked in a landmark review folder (landmark_review.h) are added as they are:
// corrected and accepted ones replace the automatic labels of the same frame, rejected ones are
// left out.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "avpuppet/personal/speaker_frames.h"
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
  // Landmark review folders (select-landmark-frames, then annotate): their corrected and
  // accepted frames are trained on, with their crops and the person's landmarks; their
  // rejected frames are dropped from the videos' frames.
  std::vector<std::filesystem::path> corrections;
  // Each reviewed frame counts as this many frames: a few dozen hand-checked frames are the
  // hard cases the automatic labels get wrong, and would otherwise weigh little among
  // thousands.
  int correction_weight = 1;
  std::function<void(const std::string&)> log;
  // The tracking pass over each video, then (asm) the training's pass over the frames.
  PassProgress progress;
};

struct PersonalTrackerResult {
  int frames = 0;   // decoded
  int faces = 0;    // tracked
  int trusted = 0;  // passed confidence and residual tests
  int used = 0;     // trained on, counting each reviewed frame correction_weight times
  int corrected = 0, accepted = 0, rejected = 0;  // reviewed frames, from the corrections
  double seconds = 0.0;
};

// Writes the model to `output` (ASM: avpuppet's .asm format; ERT: a dlib shape_predictor .dat),
// loadable with --tracker asm|ert --tracker-model output. Throws std::runtime_error for videos
// that cannot be read, a bad review folder, or too few trusted frames (at least 50, counting
// the reviewed ones).
PersonalTrackerResult TrainPersonalTracker(const std::vector<std::string>& videos,
                                           const std::filesystem::path& output,
                                           const PersonalTrackerOptions& options);

// The same on frames already tracked, for a caller that needs the tracking pass itself as well
// or trains several trackers from one pass: `tracked` comes from TrackSpeaker with keep_crops
// and a min_confidence at most options.min_confidence (so that every frame this may train on
// has its crop). The frames are judged again with options.min_confidence and outlier_z, on a
// copy: `tracked` is left as it was. options.generic and resample_fps are not used (they were
// the tracking pass's), and `seconds` counts the training only. Throws std::invalid_argument
// for a frame it would train on that has no crop, otherwise as above.
PersonalTrackerResult TrainPersonalTracker(const SpeakerFrames& tracked,
                                           const std::filesystem::path& output,
                                           const PersonalTrackerOptions& options);

}  // namespace avp::personal

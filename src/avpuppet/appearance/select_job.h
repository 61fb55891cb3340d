// `avpuppet select-frames` as a library call: track a speaker's videos, compute each frame's eye
// and mouth features, pick the frames to annotate by vector quantisation, and write the
// selection folder (see selection_file.h) with crops, a contact sheet and annotations pre-filled
// with the landmark eyelid estimate.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "avpuppet/appearance/features.h"
#include "avpuppet/appearance/frame_selection.h"
#include "avpuppet/appearance/selection_file.h"
#include "avpuppet/core/pass_progress.h"
#include "avpuppet/tracking/face_tracker.h"
#include "avpuppet/video/video_source.h"

namespace avp::appearance {

struct SelectJobOptions {
  FeatureOptions features;
  double eye_fraction = 0.017;  // per eye, as in the paper
  double mouth_fraction = 0.028;
  int min_count = 8;
  double resample_fps = 0.0;  // 0: the videos' own frames
  int crop_width = 240;       // the crops people look at, pixels
  std::function<void(const std::string& message)> log;
  PassProgress progress;  // the tracking pass and the crops' pass over each input
};

struct SelectJobResult {
  Selection selection;
  int frames = 0;                                   // decoded, over all inputs
  int frames_with_face = 0;                         // tracked successfully
  std::array<int, kRegionCount> region_failures{};  // frames whose region could not be cut
};

// Writes the selection folder `output`, which must not exist yet or be empty (a selection with
// annotations is a person's work: it is never overwritten). The folder is assembled under a
// temporary name and renamed at the end, so it appears complete or not at all. Throws
// std::runtime_error for an input that cannot be decoded, no face anywhere, or an output that
// cannot be written.
SelectJobResult SelectFramesForAnnotation(const std::vector<std::string>& inputs,
                                          tracking::FaceTracker& tracker,
                                          const std::filesystem::path& output,
                                          const SelectJobOptions& options);

}  // namespace avp::appearance

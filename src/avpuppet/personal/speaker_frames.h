// A speaker's videos tracked by the generic tracker, with what makes a frame's landmarks
// trustworthy: the tracking confidence, and a residual test against the speaker's own
// articulatory model (what the model cannot explain is a tracking error, not speech). Shared by
// train-tracker, which trains on the trusted frames, and select-landmark-frames, which shows a
// person the doubtful ones.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/core/pass_progress.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::personal {

struct SpeakerFramesOptions {
  tracking::TrackingOptions generic;
  double min_confidence = 0.5;  // tracking confidence a trusted frame needs
  // Frames whose residual is above median + outlier_z robust SDs are not trusted.
  double outlier_z = 4.0;
  double resample_fps = 0.0;
  bool keep_crops = false;  // keep each confident frame's face crop (FaceCrop), for training
  std::function<void(const std::string&)> log;
  PassProgress progress;  // the tracking pass over each video
};

struct SpeakerFrame {
  int input = 0;  // index into SpeakerFrames::videos
  int frame = 0;
  double timestamp_s = 0.0;
  double confidence = 0.0;
  Shape68 shape;  // image pixels
  articulatory::ArticulatoryFit fit;
  double residual_z = 0.0;  // robust SDs above the median residual
  bool trusted = false;     // confident and residual_z <= outlier_z
  Image crop;               // keep_crops and confident only
  Point2 origin;            // the crop's top-left in the frame
};

struct SpeakerFrames {
  std::vector<std::string> videos;        // the inputs, in the order given
  int frames = 0;                         // decoded
  std::vector<SpeakerFrame> faces;        // every frame with a face, in input and frame order
  articulatory::ArticulatoryModel model;  // trained on the confident frames
  int trusted = 0;
};

// Throws std::invalid_argument for a video that cannot be opened, std::runtime_error if fewer
// than articulatory::kMinTrainingFrames frames are confidently tracked.
SpeakerFrames TrackSpeaker(const std::vector<std::string>& videos,
                           const SpeakerFramesOptions& options);

// The trust test alone, on frames already tracked: trains `model` on the faces tracked with at
// least `min_confidence`, then sets every face's fit, residual_z and trusted, and `trusted`.
// TrackSpeaker ends with it; calling it again judges the same frames with other thresholds
// without tracking them again. Throws std::runtime_error, as TrackSpeaker does, if fewer than
// articulatory::kMinTrainingFrames faces are confident.
void JudgeSpeakerFrames(double min_confidence, double outlier_z, SpeakerFrames* frames);

// The face's surroundings (twice the landmarks' extent, clipped to the image), so a long
// video's training frames fit in memory. `origin` is the crop's top-left in the image.
struct FaceCropResult {
  Image crop;
  Point2 origin;
};
FaceCropResult FaceCrop(const Image& image, const Shape68& shape);

}  // namespace avp::personal

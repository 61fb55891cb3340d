#include "avpuppet/personal/personal_tracker.h"

#include <dlib/image_processing.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>
#include <utility>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/landmarks/asm_model.h"
#include "avpuppet/landmarks/ert_model.h"
#include "avpuppet/personal/landmark_review.h"
#include "avpuppet/personal/speaker_frames.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::personal {
namespace {

// A training frame: the face's surroundings (FaceCrop) and the shape in the crop's pixels.
struct Sample {
  Image crop;
  Shape68 shape;
};

void TrainErt(const std::vector<Sample>& samples, const std::filesystem::path& output) {
  const landmarks::ErtModel generic = landmarks::ErtModel::Load(landmarks::kDefaultErtModel);
  dlib::array<dlib::array2d<unsigned char>> images(samples.size());
  std::vector<std::vector<dlib::full_object_detection>> objects(samples.size());
  // dlib's trainer takes integer landmark positions, which returns as jitter (1.15x the generic
  // tracker's on GRID s1). Crops enlarged 4x made the model steadier (0.77x) but pulled it away
  // from the generic tracker (NME 0.052 instead of 0.012), with either grey conversion, so the
  // crops stay at their own scale until that is understood.
  constexpr int kUpscale = 1;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const Image& c = samples[k].crop;
    // Intensity as dlib (and ErtModel at run time) computes it: (b + g + r) / 3.
    cv::Mat grey(c.height(), c.width(), CV_8U), big;
    for (int y = 0; y < c.height(); ++y)
      for (int x = 0; x < c.width(); ++x) {
        const std::uint8_t* p = c.row(y) + std::size_t(x) * std::size_t(c.channels());
        grey.at<std::uint8_t>(y, x) =
            c.channels() == 3 ? static_cast<std::uint8_t>((p[0] + p[1] + p[2]) / 3) : p[0];
      }
    cv::resize(grey, big, cv::Size(), kUpscale, kUpscale, cv::INTER_LINEAR);
    images[k].set_size(big.rows, big.cols);
    for (int y = 0; y < big.rows; ++y)
      for (int x = 0; x < big.cols; ++x) images[k][y][x] = big.at<std::uint8_t>(y, x);
    // Pixel centres: x_big = kUpscale * (x + 0.5) - 0.5.
    Shape68 shape = samples[k].shape;
    for (Point2& p : shape.points) p = {kUpscale * (p.x + 0.5) - 0.5, kUpscale * (p.y + 0.5) - 0.5};
    // The box in the generic model's convention, so detection boxes start the new model right.
    const Box box = generic.BoxFromShape(shape);
    const dlib::rectangle rect(long(std::lround(box.left)), long(std::lround(box.top)),
                               long(std::lround(box.left + box.width - 1)),
                               long(std::lround(box.top + box.height - 1)));
    std::vector<dlib::point> parts;
    for (const Point2& p : shape.points)
      parts.emplace_back(long(std::lround(p.x)), long(std::lround(p.y)));
    objects[k].emplace_back(rect, parts);
  }
  dlib::shape_predictor_trainer trainer;
  // Fewer trees and less oversampling than dlib's defaults: one speaker varies far less than
  // the in-the-wild training set, and the trainer then runs in minutes.
  trainer.set_oversampling_amount(10);
  trainer.set_num_trees_per_cascade_level(200);
  trainer.set_cascade_depth(10);
  trainer.set_tree_depth(4);
  trainer.set_nu(0.1);
  trainer.set_num_threads(2);
  const dlib::shape_predictor predictor = trainer.train(images, objects);
  const std::filesystem::path partial = PartialPath(output);
  dlib::serialize(partial.string()) << predictor;
  CommitPartial(partial, output);
}

}  // namespace

PersonalTrackerResult TrainPersonalTracker(const std::vector<std::string>& videos,
                                           const std::filesystem::path& output,
                                           const PersonalTrackerOptions& options) {
  if (options.backend != "asm" && options.backend != "ert")
    throw std::invalid_argument("unknown tracker backend '" + options.backend +
                                "' (expected asm or ert)");
  if (options.correction_weight < 1)
    throw std::invalid_argument("correction weight must be at least 1");
  const auto start = std::chrono::steady_clock::now();
  const auto log = [&](const std::string& m) {
    if (options.log) options.log(m);
  };
  PersonalTrackerResult result;
  // Read the reviews first: a bad folder should fail before the long tracking pass.
  std::vector<Sample> reviewed;
  std::set<std::pair<std::string, int>> decided;  // (input, frame) a person has seen
  for (const std::filesystem::path& dir : options.corrections) {
    ReviewedFrames r = LoadReviewedFrames(dir);
    result.corrected += r.corrected;
    result.accepted += r.accepted;
    result.rejected += int(r.rejected.size());
    for (ReviewedFrame& f : r.frames) {
      decided.insert({f.input, f.frame});
      reviewed.push_back({std::move(f.crop), f.shape});
    }
    decided.insert(r.rejected.begin(), r.rejected.end());
  }

  SpeakerFramesOptions speaker;
  speaker.generic = options.generic;
  speaker.min_confidence = options.min_confidence;
  speaker.outlier_z = options.outlier_z;
  speaker.resample_fps = options.resample_fps;
  speaker.keep_crops = true;
  speaker.log = options.log;
  SpeakerFrames tracked = TrackSpeaker(videos, speaker);
  result.frames = tracked.frames;
  result.faces = static_cast<int>(tracked.faces.size());

  std::vector<Sample> trusted;
  for (SpeakerFrame& f : tracked.faces) {
    if (!f.trusted || decided.count({videos[std::size_t(f.input)], f.frame})) continue;
    Shape68 shape = options.denoise ? tracked.model.Reconstruct(f.fit.parameters, f.fit.rotation,
                                                                f.fit.head_to_image)
                                    : f.shape;
    for (Point2& p : shape.points) p = p - f.origin;
    trusted.push_back({std::move(f.crop), shape});
  }
  tracked.faces.clear();
  result.trusted = static_cast<int>(trusted.size() + reviewed.size());
  if (result.trusted < 50)
    throw std::runtime_error("only " + std::to_string(result.trusted) +
                             " trustworthy frames; a tracker needs at least 50");
  // The reviewed frames all go in; the automatic ones fill the rest, evenly spaced.
  const std::size_t budget = std::size_t(std::max(options.max_frames, 50));
  const std::size_t n = std::min(
      trusted.size(), budget > reviewed.size() ? budget - reviewed.size() : std::size_t(0));
  std::vector<Sample> used;
  for (std::size_t k = 0; k < n; ++k) used.push_back(std::move(trusted[k * trusted.size() / n]));
  trusted.clear();
  for (const Sample& s : reviewed)
    for (int w = 0; w < options.correction_weight; ++w) used.push_back(s);
  result.used = static_cast<int>(used.size());
  log("training a personal " + options.backend + " on " + std::to_string(result.used) + " frames" +
      (reviewed.empty() ? std::string()
                        : " (" + std::to_string(reviewed.size()) + " reviewed by a person)"));

  if (options.backend == "asm") {
    landmarks::AsmTrainingOptions asm_options;
    asm_options.detector_box_mean =
        landmarks::ErtModel::Load(landmarks::kDefaultErtModel).MeanShape();
    std::vector<Shape68> labels;
    for (const Sample& s : used) labels.push_back(s.shape);
    const landmarks::AsmModel asm_model = landmarks::TrainAsm(
        labels, [&](int k) { return used[std::size_t(k)].crop; }, asm_options);
    landmarks::SaveAsmModel(output, asm_model);
  } else {
    TrainErt(used, output);
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace avp::personal

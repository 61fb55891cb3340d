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

namespace fs = std::filesystem;

// A training frame: the face's surroundings (FaceCrop), owned by the tracked frames or by the
// reviews, and the shape in the crop's pixels.
struct Sample {
  const Image* crop = nullptr;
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
    const Image& c = *samples[k].crop;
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
  try {
    dlib::serialize(partial.string()) << predictor;
  } catch (...) {
    DiscardPartial(partial);
    throw;
  }
  CommitPartial(partial, output);
}

void CheckOptions(const PersonalTrackerOptions& options) {
  if (options.backend != "asm" && options.backend != "ert")
    throw std::invalid_argument("unknown tracker backend '" + options.backend +
                                "' (expected asm or ert)");
  if (options.correction_weight < 1)
    throw std::invalid_argument("correction weight must be at least 1");
}

// What a person decided in the review folders.
struct Reviews {
  std::vector<ReviewedFrame> frames;              // corrected and accepted: trained on
  std::set<std::pair<std::string, int>> decided;  // (input, frame) a person has seen
  int corrected = 0, accepted = 0, rejected = 0;
};

Reviews LoadReviews(const std::vector<fs::path>& dirs) {
  Reviews reviews;
  for (const fs::path& dir : dirs) {
    ReviewedFrames r = LoadReviewedFrames(dir);
    reviews.corrected += r.corrected;
    reviews.accepted += r.accepted;
    reviews.rejected += int(r.rejected.size());
    for (ReviewedFrame& f : r.frames) {
      reviews.decided.insert({f.input, f.frame});
      reviews.frames.push_back(std::move(f));
    }
    reviews.decided.insert(r.rejected.begin(), r.rejected.end());
  }
  return reviews;
}

// The indices of the faces to train on: trusted, not seen by a person, evenly spaced within
// the budget the reviewed frames leave. Sets result->trusted.
std::vector<std::size_t> ChooseFaces(const SpeakerFrames& judged, const Reviews& reviews,
                                     const PersonalTrackerOptions& options,
                                     PersonalTrackerResult* result) {
  std::vector<std::size_t> trusted;
  for (std::size_t k = 0; k < judged.faces.size(); ++k) {
    const SpeakerFrame& f = judged.faces[k];
    if (f.trusted && !reviews.decided.count({judged.videos[std::size_t(f.input)], f.frame}))
      trusted.push_back(k);
  }
  result->trusted = static_cast<int>(trusted.size() + reviews.frames.size());
  if (result->trusted < 50)
    throw std::runtime_error("only " + std::to_string(result->trusted) +
                             " trustworthy frames; a tracker needs at least 50");
  const std::size_t budget = std::size_t(std::max(options.max_frames, 50));
  const std::size_t n =
      std::min(trusted.size(),
               budget > reviews.frames.size() ? budget - reviews.frames.size() : std::size_t(0));
  std::vector<std::size_t> chosen;
  for (std::size_t k = 0; k < n; ++k) chosen.push_back(trusted[k * trusted.size() / n]);
  return chosen;
}

// Trains on the chosen faces - labels from `judged`, crops from `pixels` (the same frames) -
// and on every reviewed frame, correction_weight times; writes the model. Sets result->used.
void Train(const SpeakerFrames& judged, const SpeakerFrames& pixels,
           const std::vector<std::size_t>& chosen, const Reviews& reviews, const fs::path& output,
           const PersonalTrackerOptions& options, PersonalTrackerResult* result) {
  std::vector<Sample> used;
  for (std::size_t k : chosen) {
    const SpeakerFrame& f = judged.faces[k];
    const SpeakerFrame& p = pixels.faces[k];
    if (p.crop.empty())
      throw std::invalid_argument(
          judged.videos[std::size_t(f.input)] + ": frame " + std::to_string(f.frame) +
          " has no crop to train on (track with keep_crops and at most the tracker's "
          "min_confidence)");
    Shape68 shape = options.denoise ? judged.model.Reconstruct(f.fit.parameters, f.fit.rotation,
                                                               f.fit.head_to_image)
                                    : f.shape;
    for (Point2& q : shape.points) q = q - p.origin;
    used.push_back({&p.crop, shape});
  }
  for (const ReviewedFrame& r : reviews.frames)
    for (int w = 0; w < options.correction_weight; ++w) used.push_back({&r.crop, r.shape});
  result->used = static_cast<int>(used.size());
  if (options.log)
    options.log("training a personal " + options.backend + " on " + std::to_string(result->used) +
                " frames" +
                (reviews.frames.empty()
                     ? std::string()
                     : " (" + std::to_string(reviews.frames.size()) + " reviewed by a person)"));

  if (options.backend == "asm") {
    landmarks::AsmTrainingOptions asm_options;
    asm_options.detector_box_mean =
        landmarks::ErtModel::Load(landmarks::kDefaultErtModel).MeanShape();
    std::vector<Shape68> labels;
    for (const Sample& s : used) labels.push_back(s.shape);
    const landmarks::AsmModel asm_model = landmarks::TrainAsm(
        labels,
        [&](int k) {
          ReportPass(options.progress, "training the asm", k + 1, int(used.size()));
          return *used[std::size_t(k)].crop;
        },
        asm_options);
    landmarks::SaveAsmModel(output, asm_model);
  } else {
    TrainErt(used, output);
  }
}

PersonalTrackerResult CountsOf(const SpeakerFrames& tracked, const Reviews& reviews) {
  PersonalTrackerResult result;
  result.frames = tracked.frames;
  result.faces = static_cast<int>(tracked.faces.size());
  result.corrected = reviews.corrected;
  result.accepted = reviews.accepted;
  result.rejected = reviews.rejected;
  return result;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

PersonalTrackerResult TrainPersonalTracker(const std::vector<std::string>& videos,
                                           const fs::path& output,
                                           const PersonalTrackerOptions& options) {
  CheckOptions(options);
  const auto start = std::chrono::steady_clock::now();
  // Read the reviews first: a bad folder should fail before the long tracking pass.
  const Reviews reviews = LoadReviews(options.corrections);
  SpeakerFramesOptions speaker;
  speaker.generic = options.generic;
  speaker.min_confidence = options.min_confidence;
  speaker.outlier_z = options.outlier_z;
  speaker.resample_fps = options.resample_fps;
  speaker.keep_crops = true;
  speaker.log = options.log;
  speaker.progress = options.progress;
  SpeakerFrames tracked = TrackSpeaker(videos, speaker);
  PersonalTrackerResult result = CountsOf(tracked, reviews);
  const std::vector<std::size_t> chosen = ChooseFaces(tracked, reviews, options, &result);
  // Only the chosen frames' crops are trained on; a long video's others would otherwise stay
  // in memory through the training.
  std::vector<bool> keep(tracked.faces.size(), false);
  for (std::size_t k : chosen) keep[k] = true;
  for (std::size_t k = 0; k < keep.size(); ++k)
    if (!keep[k]) tracked.faces[k].crop = Image();
  Train(tracked, tracked, chosen, reviews, output, options, &result);
  result.seconds = SecondsSince(start);
  return result;
}

PersonalTrackerResult TrainPersonalTracker(const SpeakerFrames& tracked, const fs::path& output,
                                           const PersonalTrackerOptions& options) {
  CheckOptions(options);
  const auto start = std::chrono::steady_clock::now();
  const Reviews reviews = LoadReviews(options.corrections);
  // Judged on a copy without the crops, which are most of the memory and stay in `tracked`.
  SpeakerFrames judged;
  judged.videos = tracked.videos;
  judged.frames = tracked.frames;
  judged.faces.reserve(tracked.faces.size());
  for (const SpeakerFrame& f : tracked.faces) {
    SpeakerFrame& g = judged.faces.emplace_back();
    g.input = f.input;
    g.frame = f.frame;
    g.timestamp_s = f.timestamp_s;
    g.confidence = f.confidence;
    g.shape = f.shape;
  }
  JudgeSpeakerFrames(options.min_confidence, options.outlier_z, &judged);
  PersonalTrackerResult result = CountsOf(tracked, reviews);
  const std::vector<std::size_t> chosen = ChooseFaces(judged, reviews, options, &result);
  Train(judged, tracked, chosen, reviews, output, options, &result);
  result.seconds = SecondsSince(start);
  return result;
}

}  // namespace avp::personal

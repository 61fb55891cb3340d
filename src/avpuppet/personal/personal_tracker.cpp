#include "avpuppet/personal/personal_tracker.h"

#include <dlib/image_processing.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/landmarks/asm_model.h"
#include "avpuppet/landmarks/ert_model.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::personal {
namespace {

// A kept frame: the face's surroundings only (twice the landmarks' extent), so a long video's
// training frames fit in memory; the shape is in the crop's pixels.
struct Sample {
  Image crop;
  Shape68 shape;
};

Sample CropAround(const Image& image, const Shape68& shape) {
  const Box b = BoundingBox(shape);
  const int x0 = std::max(0, int(b.left - b.width / 2)),
            y0 = std::max(0, int(b.top - b.height / 2));
  const int x1 = std::min(image.width(), int(b.left + 1.5 * b.width) + 1);
  const int y1 = std::min(image.height(), int(b.top + 1.5 * b.height) + 1);
  Sample s{Image(x1 - x0, y1 - y0, image.channels()), shape};
  for (int y = y0; y < y1; ++y)
    std::copy(image.row(y) + std::size_t(x0) * std::size_t(image.channels()),
              image.row(y) + std::size_t(x1) * std::size_t(image.channels()), s.crop.row(y - y0));
  for (Point2& p : s.shape.points) p = {p.x - x0, p.y - y0};
  return s;
}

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
  const auto start = std::chrono::steady_clock::now();
  const auto log = [&](const std::string& m) {
    if (options.log) options.log(m);
  };
  PersonalTrackerResult result;
  auto tracker = tracking::CreateFaceTracker(options.generic);
  std::vector<Sample> samples;
  for (const std::string& video : videos) {
    log("tracking " + video);
    video::SourceOptions source;
    source.path = video;
    source.resample_fps = options.resample_fps;
    if (std::string error = source.Check(); !error.empty()) throw std::invalid_argument(error);
    auto stream = tracking::OpenSource(source, true);
    tracking::TrackSource(*stream, *tracker, [&](const Frame& frame, const TrackRecord& r) {
      ++result.frames;
      if (!r.success) return true;
      ++result.faces;
      if (r.confidence >= options.min_confidence)
        samples.push_back(CropAround(frame.image, r.landmarks));
      return true;
    });
  }
  if (samples.size() < std::size_t(articulatory::kMinTrainingFrames))
    throw std::runtime_error("too few confidently tracked frames (" +
                             std::to_string(samples.size()) + ") to train a tracker");

  // The speaker's articulatory model explains speech; what it cannot explain is a tracking error.
  std::vector<Shape68> shapes;
  for (const Sample& s : samples) shapes.push_back(s.shape);
  const articulatory::ArticulatoryModel model = articulatory::TrainModel(shapes, {});
  std::vector<double> residual;
  std::vector<articulatory::ArticulatoryFit> fits;
  for (const Sample& s : samples) {
    fits.push_back(articulatory::FitShape(model, s.shape));
    residual.push_back(fits.back().rms_error);
  }
  const double median = Median(residual);
  std::vector<double> deviation;
  for (double r : residual) deviation.push_back(std::abs(r - median));
  const double limit = median + options.outlier_z * 1.4826 * Median(deviation);
  std::vector<Sample> trusted;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (residual[k] > limit) continue;
    Sample s = std::move(samples[k]);
    if (options.denoise)
      s.shape = model.Reconstruct(fits[k].parameters, fits[k].rotation, fits[k].head_to_image);
    trusted.push_back(std::move(s));
  }
  samples.clear();
  result.trusted = static_cast<int>(trusted.size());
  if (result.trusted < 50)
    throw std::runtime_error("only " + std::to_string(result.trusted) +
                             " trustworthy frames; a tracker needs at least 50");
  std::vector<Sample> used;
  const std::size_t n =
      std::min<std::size_t>(trusted.size(), std::size_t(std::max(options.max_frames, 50)));
  for (std::size_t k = 0; k < n; ++k) used.push_back(std::move(trusted[k * trusted.size() / n]));
  result.used = static_cast<int>(used.size());
  log("training a personal " + options.backend + " on " + std::to_string(result.used) + " frames");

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

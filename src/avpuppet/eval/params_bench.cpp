#include "avpuppet/eval/params_bench.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include <opencv2/core.hpp>

#include "avpuppet/appearance/dct.h"
#include "avpuppet/appearance/features.h"
#include "avpuppet/articulatory/articulatory_model.h"

namespace avp::eval {

ParamsBench BenchParams(const std::vector<std::filesystem::path>& clips,
                        const tracking::TrackingOptions& tracking, int repeats) {
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  ParamsBench bench;
  auto tracker = tracking::CreateFaceTracker(tracking);
  std::vector<Shape68> shapes;
  int all_frames = 0;
  double track_seconds = 0.0, features_seconds = 0.0;
  const appearance::FeatureOptions features;
  for (const std::filesystem::path& clip : clips) {
    video::SourceOptions source;
    source.path = clip.string();
    auto stream = tracking::OpenSource(source, true);
    double clip_features = 0.0;
    const auto start = Clock::now();
    const tracking::TrackVideoResult result =
        tracking::TrackSource(*stream, *tracker, [&](const Frame& frame, const TrackRecord& r) {
          if (!r.success) return true;
          const auto t = Clock::now();
          appearance::ExtractFeatures(frame.image, r.landmarks, features);
          clip_features += seconds(t, Clock::now());
          return true;
        });
    track_seconds += seconds(start, Clock::now()) - clip_features;
    features_seconds += clip_features;
    all_frames += static_cast<int>(result.records.size());
    for (const TrackRecord& r : result.records)
      if (r.success) shapes.push_back(r.landmarks);
  }
  if (shapes.size() < static_cast<std::size_t>(articulatory::kMinTrainingFrames))
    throw std::runtime_error("too few tracked frames to train a model");
  bench.frames = static_cast<int>(shapes.size());
  bench.track_fps = all_frames / track_seconds;

  const auto train_start = Clock::now();
  const articulatory::ArticulatoryModel model = articulatory::TrainModel(shapes, {});
  bench.train_seconds = seconds(train_start, Clock::now());

  double best = 1e30, sink = 0.0;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    const auto start = Clock::now();
    for (const Shape68& shape : shapes) sink += articulatory::FitShape(model, shape).rms_error;
    best = std::min(best, seconds(start, Clock::now()));
  }
  bench.fit_fps = sink >= 0.0 ? bench.frames / best : 0.0;  // sink keeps the loop alive
  bench.features_fps = bench.frames / features_seconds;

  // The DCT alone: our partial transform against OpenCV's full one, on the eye patch.
  const appearance::RegionOptions& eye = features.eye;
  std::vector<float> patch(static_cast<std::size_t>(eye.patch_width * eye.patch_height));
  for (std::size_t i = 0; i < patch.size(); ++i) patch[i] = float((i * 37) % 251);
  const appearance::PartialDct dct(eye.patch_height, eye.patch_width, eye.block);
  constexpr int kCalls = 20000;
  auto start = Clock::now();
  for (int i = 0; i < kCalls; ++i) sink += dct.Features(patch)[std::size_t(i % 224)];
  bench.partial_dct_per_s = kCalls / seconds(start, Clock::now());
  cv::Mat in(eye.patch_height, eye.patch_width, CV_32F, patch.data()), out;
  start = Clock::now();
  for (int i = 0; i < kCalls; ++i) {
    cv::dct(in, out);
    std::vector<float> block;
    block.reserve(224);
    for (int r = 0; r < eye.block; ++r)
      for (int c = 0; c < eye.block; ++c)
        if (r || c) block.push_back(out.at<float>(r, c));
    sink += block[std::size_t(i % 224)];
  }
  bench.opencv_dct_per_s = sink != 0.0 ? kCalls / seconds(start, Clock::now()) : 0.0;
  return bench;
}

}  // namespace avp::eval

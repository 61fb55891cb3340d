#include "avpuppet/eval/params_bench.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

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
  double track_seconds = 0.0;
  for (const std::filesystem::path& clip : clips) {
    video::SourceOptions source;
    source.path = clip.string();
    auto stream = tracking::OpenSource(source, true);
    const auto start = Clock::now();
    const tracking::TrackVideoResult result = tracking::TrackSource(*stream, *tracker);
    track_seconds += seconds(start, Clock::now());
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
  return bench;
}

}  // namespace avp::eval

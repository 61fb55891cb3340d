#include "avpuppet/personal/speaker_frames.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "avpuppet/core/geometry.h"
#include "avpuppet/core/statistics.h"

namespace avp::personal {

FaceCropResult FaceCrop(const Image& image, const Shape68& shape) {
  const Box b = BoundingBox(shape);
  const int x0 = std::clamp(int(b.left - b.width / 2), 0, std::max(image.width() - 1, 0));
  const int y0 = std::clamp(int(b.top - b.height / 2), 0, std::max(image.height() - 1, 0));
  const int x1 = std::clamp(int(b.left + 1.5 * b.width) + 1, x0 + 1, image.width());
  const int y1 = std::clamp(int(b.top + 1.5 * b.height) + 1, y0 + 1, image.height());
  FaceCropResult r{Image(x1 - x0, y1 - y0, image.channels()), {double(x0), double(y0)}};
  for (int y = y0; y < y1; ++y)
    std::copy(image.row(y) + std::size_t(x0) * std::size_t(image.channels()),
              image.row(y) + std::size_t(x1) * std::size_t(image.channels()), r.crop.row(y - y0));
  return r;
}

void JudgeSpeakerFrames(double min_confidence, double outlier_z, SpeakerFrames* frames) {
  std::vector<Shape68> confident;
  for (const SpeakerFrame& f : frames->faces)
    if (f.confidence >= min_confidence) confident.push_back(f.shape);
  if (confident.size() < std::size_t(articulatory::kMinTrainingFrames))
    throw std::runtime_error("too few confidently tracked frames (" +
                             std::to_string(confident.size()) + ") to train a tracker");
  frames->model = articulatory::TrainModel(confident, {});

  // The residual's robust spread over the confident frames; every face is scored against it.
  std::vector<double> residuals;
  for (SpeakerFrame& f : frames->faces) {
    f.fit = articulatory::FitShape(frames->model, f.shape);
    if (f.confidence >= min_confidence) residuals.push_back(f.fit.rms_error);
  }
  const double median = Median(residuals);
  std::vector<double> deviation;
  for (double r : residuals) deviation.push_back(std::abs(r - median));
  const double sd = std::max(1.4826 * Median(deviation), 1e-9);
  frames->trusted = 0;
  for (SpeakerFrame& f : frames->faces) {
    f.residual_z = (f.fit.rms_error - median) / sd;
    f.trusted = f.confidence >= min_confidence && f.residual_z <= outlier_z;
    frames->trusted += f.trusted;
  }
}

SpeakerFrames TrackSpeaker(const std::vector<std::string>& videos,
                           const SpeakerFramesOptions& options) {
  const auto log = [&](const std::string& m) {
    if (options.log) options.log(m);
  };
  SpeakerFrames result;
  result.videos = videos;
  auto tracker = tracking::CreateFaceTracker(options.generic);
  for (std::size_t i = 0; i < videos.size(); ++i) {
    log("tracking " + videos[i]);
    video::SourceOptions source;
    source.path = videos[i];
    source.resample_fps = options.resample_fps;
    if (std::string error = source.Check(); !error.empty()) throw std::invalid_argument(error);
    auto stream = tracking::OpenSource(source, true);
    const std::string pass = InputPass("tracking", videos[i], i, videos.size());
    const int total = video::ExpectedFrames(stream->Info());
    tracking::TrackSource(*stream, *tracker, [&](const Frame& frame, const TrackRecord& r) {
      ReportPass(options.progress, pass, frame.index + 1, total);
      ++result.frames;
      if (!r.success) return true;
      SpeakerFrame f;
      f.input = int(i);
      f.frame = frame.index;
      f.timestamp_s = frame.timestamp_s;
      f.confidence = r.confidence;
      f.shape = r.landmarks;
      if (options.keep_crops && r.confidence >= options.min_confidence) {
        FaceCropResult c = FaceCrop(frame.image, r.landmarks);
        f.crop = std::move(c.crop);
        f.origin = c.origin;
      }
      result.faces.push_back(std::move(f));
      return true;
    });
  }
  JudgeSpeakerFrames(options.min_confidence, options.outlier_z, &result);
  return result;
}

}  // namespace avp::personal

#include "avpuppet/eval/track_bench.h"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <algorithm>
#include <chrono>
#include <iterator>
#include <memory>

#include "avpuppet/core/geometry.h"
#include "avpuppet/detection/dlib_interop.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::eval {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

TrackAgreement CompareTracks(const std::vector<TrackRecord>& a, const std::vector<TrackRecord>& b) {
  TrackAgreement out;
  const std::size_t n = std::min(a.size(), b.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (a[i].success && b[i].success) {
      const double d = NormalisedMeanError(a[i].landmarks, b[i].landmarks);
      sum += d;
      out.max_normalised_difference = std::max(out.max_normalised_difference, d);
      ++out.frames_compared;
    } else if (a[i].success) {
      ++out.frames_only_a;
    } else if (b[i].success) {
      ++out.frames_only_b;
    }
  }
  if (out.frames_compared) out.mean_normalised_difference = sum / out.frames_compared;
  return out;
}

double StablePointJitter(const std::vector<TrackRecord>& records) {
  using namespace landmark;
  static constexpr int kStable[] = {kNasion,
                                    kNasion + 1,
                                    kNasion + 2,
                                    kNoseTip,
                                    kRightEyeOuterCorner,
                                    kRightEyeInnerCorner,
                                    kLeftEyeInnerCorner,
                                    kLeftEyeOuterCorner};
  double sum = 0.0;
  int pairs = 0;
  for (std::size_t i = 1; i < records.size(); ++i) {
    const TrackRecord& a = records[i - 1];
    const TrackRecord& b = records[i];
    if (!a.success || !b.success) continue;
    double moved = 0.0;
    for (int k : kStable) moved += Distance(a.landmarks[k], b.landmarks[k]);
    sum += moved / std::size(kStable) / InterocularDistance(a.landmarks);
    ++pairs;
  }
  return pairs ? sum / pairs : 0.0;
}

std::vector<TrackRecord> DetectEveryFrameWithDlib(const video::SourceOptions& source_options,
                                                  const std::filesystem::path& model,
                                                  double* seconds, double* startup_seconds) {
  const auto load = std::chrono::steady_clock::now();
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor predictor;
  dlib::deserialize(model.string()) >> predictor;
  if (startup_seconds) *startup_seconds = Seconds(load);
  const auto start = std::chrono::steady_clock::now();
  auto source = video::VideoSource::Open(source_options);
  std::vector<TrackRecord> records;
  Frame frame;
  while (source->Read(&frame)) {
    TrackRecord r;
    r.frame = frame.index;
    r.timestamp_s = frame.timestamp_s;
    cv::Mat mat = video::AsMat(frame.image);
    dlib::cv_image<dlib::bgr_pixel> view(mat);
    const std::vector<dlib::rectangle> faces = detector(view);
    if (!faces.empty()) {
      const dlib::rectangle largest = *std::max_element(
          faces.begin(), faces.end(),
          [](const dlib::rectangle& x, const dlib::rectangle& y) { return x.area() < y.area(); });
      r.success = true;
      r.confidence = 1.0;
      r.face_box = detection::FromDlib(largest);
      r.box_source = BoxSource::kDetected;
      r.landmarks = detection::FromDlib(predictor(view, largest));
    }
    records.push_back(r);
  }
  if (seconds) *seconds = Seconds(start);
  return records;
}

ClipBench BenchTrack(const std::filesystem::path& clip, const BenchOptions& options) {
  ClipBench bench;
  bench.clip = clip;
  video::SourceOptions source;
  source.path = clip;
  const int repeats = std::max(1, options.repeats);

  double decode_s = 1e300;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    auto s = video::VideoSource::Open(source);
    Frame frame;
    int n = 0;
    while (s->Read(&frame)) ++n;
    decode_s = std::min(decode_s, Seconds(start));
    bench.frames = n;
  }

  double dlib_s = 0.0;
  const std::vector<TrackRecord> dlib_records =
      DetectEveryFrameWithDlib(source, landmarks::DlibBaselineModel(options.tracking.landmarks),
                               &dlib_s, &bench.dlib_startup_s);

  bench.track_startup_s = 1e300;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    const std::unique_ptr<tracking::FaceTracker> tracker =
        tracking::CreateFaceTracker(options.tracking);
    bench.track_startup_s = std::min(bench.track_startup_s, Seconds(start));
  }

  tracking::TrackVideoOptions track_options;
  track_options.source = source;
  track_options.tracking = options.tracking;
  double track_s = 1e300;
  tracking::TrackVideoResult tracked;
  for (int i = 0; i < repeats; ++i) {
    tracked = tracking::TrackVideo(track_options);
    track_s = std::min(track_s, tracked.seconds);
  }
  bench.stats = tracked.stats;
  bench.decode_fps = bench.frames / decode_s;
  bench.dlib_fps = bench.frames / dlib_s;
  bench.track_fps = bench.frames / track_s;
  bench.agreement = CompareTracks(tracked.records, dlib_records);
  bench.track_jitter = StablePointJitter(tracked.records);
  bench.dlib_jitter = StablePointJitter(dlib_records);
  return bench;
}

}  // namespace avp::eval

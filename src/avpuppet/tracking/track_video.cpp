#include "avpuppet/tracking/track_video.h"

#include <chrono>

namespace avp::tracking {

std::unique_ptr<FaceTracker> CreateFaceTracker(const TrackingOptions& options) {
  return std::make_unique<FaceTracker>(options.tracker,
                                       detection::FaceDetector::Create(options.detector),
                                       landmarks::LandmarkTracker::Create(options.landmarks),
                                       detection::FaceVerifier::Create(options.verifier));
}

TrackVideoResult TrackVideo(const TrackVideoOptions& options, const FrameCallback& on_frame) {
  std::unique_ptr<FaceTracker> tracker = CreateFaceTracker(options.tracking);
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<video::VideoSource> source = video::VideoSource::Open(options.source);
  if (options.prefetch) source = std::make_unique<video::PrefetchingSource>(std::move(source));

  TrackVideoResult result;
  result.stream = source->Info();
  if (result.stream.frame_count)
    result.records.reserve(static_cast<std::size_t>(*result.stream.frame_count));
  Frame frame;
  while (source->Read(&frame)) {
    result.records.push_back(tracker->Track(frame));
    if (on_frame && !on_frame(frame, result.records.back())) break;
  }
  result.stats = tracker->Stats();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace avp::tracking

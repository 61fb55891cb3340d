#include "avpuppet/tracking/track_video.h"

#include <chrono>
#include <future>

namespace avp::tracking {

std::unique_ptr<FaceTracker> CreateFaceTracker(const TrackingOptions& options) {
  // The landmark model (~0.6 s to read) loads on the second core while the detectors are built.
  std::future<std::unique_ptr<landmarks::LandmarkTracker>> model =
      std::async(std::launch::async, landmarks::LandmarkTracker::Create, options.landmarks);
  auto detector = detection::FaceDetector::Create(options.detector);
  auto verifier = detection::FaceVerifier::Create(options.verifier);
  return std::make_unique<FaceTracker>(options.tracker, std::move(detector), model.get(),
                                       std::move(verifier));
}

std::unique_ptr<video::VideoSource> OpenSource(const video::SourceOptions& options, bool prefetch) {
  std::unique_ptr<video::VideoSource> source = video::VideoSource::Open(options);
  if (prefetch) source = std::make_unique<video::PrefetchingSource>(std::move(source));
  return source;
}

TrackVideoResult TrackSource(video::VideoSource& source, FaceTracker& tracker,
                             const FrameCallback& on_frame, bool keep) {
  const auto start = std::chrono::steady_clock::now();
  tracker.Reset();
  const TrackerStats before = tracker.Stats();
  TrackVideoResult result;
  result.stream = source.Info();
  if (result.stream.frame_count && keep)
    result.records.reserve(static_cast<std::size_t>(*result.stream.frame_count));
  Frame frame;
  while (source.Read(&frame)) {
    TrackRecord record = tracker.Track(frame);
    if (on_frame && !on_frame(frame, record)) {
      if (keep) result.records.push_back(std::move(record));
      break;
    }
    if (keep) result.records.push_back(std::move(record));
  }
  const TrackerStats& after = tracker.Stats();
  result.stats = {after.frames - before.frames,         after.tracked - before.tracked,
                  after.detections - before.detections, after.verifications - before.verifications,
                  after.losses - before.losses,         after.no_face - before.no_face};
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

TrackVideoResult TrackVideo(const TrackVideoOptions& options, const FrameCallback& on_frame) {
  std::unique_ptr<FaceTracker> tracker = CreateFaceTracker(options.tracking);
  // Timed from here: opening the input is part of the job, loading the models is not.
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<video::VideoSource> source = OpenSource(options.source, options.prefetch);
  TrackVideoResult result = TrackSource(*source, *tracker, on_frame);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace avp::tracking

// The `avpuppet track` job as a library call: open a source, follow the face through every
// frame, hand each record (with its frame) to the caller.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "avpuppet/core/types.h"
#include "avpuppet/detection/face_detector.h"
#include "avpuppet/detection/face_verifier.h"
#include "avpuppet/landmarks/landmark_tracker.h"
#include "avpuppet/tracking/face_tracker.h"
#include "avpuppet/video/video_source.h"

namespace avp::tracking {

struct TrackingOptions {
  detection::DetectorOptions detector;
  landmarks::LandmarkTrackerOptions landmarks;
  detection::VerifierOptions verifier;
  FaceTrackerOptions tracker;
};

// Builds a FaceTracker from options (loads the models). Throws on bad options or model files.
std::unique_ptr<FaceTracker> CreateFaceTracker(const TrackingOptions& options);

struct TrackVideoResult {
  video::StreamInfo stream;
  std::vector<TrackRecord> records;  // one per output frame, in order
  TrackerStats stats;
  double seconds = 0.0;  // wall time of decode + tracking
};

// Called after each frame is tracked, in order, on the calling thread. Return false to stop.
using FrameCallback = std::function<bool(const Frame& frame, const TrackRecord& record)>;

struct TrackVideoOptions {
  video::SourceOptions source;
  TrackingOptions tracking;
  bool prefetch = true;  // decode on a second thread
};

// Opens the source described by `options` (with a prefetching wrapper if asked). Throws
// std::runtime_error with a one-line message for an input that cannot be opened.
std::unique_ptr<video::VideoSource> OpenSource(const video::SourceOptions& options, bool prefetch);

// Follows the face through every frame of an opened source with an existing tracker (models
// loaded once for many inputs). The tracker is Reset() first: a new input is a new sequence.
// With `keep` false the records are only handed to `on_frame` (result.records stays empty), so
// that a stream without end (a camera) holds no memory for its past frames.
TrackVideoResult TrackSource(video::VideoSource& source, FaceTracker& tracker,
                             const FrameCallback& on_frame = {}, bool keep = true);

// Both of the above plus CreateFaceTracker. Throws std::runtime_error for an input that cannot
// be opened or decoded, or models that cannot be loaded.
TrackVideoResult TrackVideo(const TrackVideoOptions& options, const FrameCallback& on_frame = {});

}  // namespace avp::tracking

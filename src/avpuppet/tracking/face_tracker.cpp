#include "avpuppet/tracking/face_tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "avpuppet/core/geometry.h"

namespace avp::tracking {

std::string FaceTrackerOptions::Check() const {
  if (redetect_interval < 0) return "redetect interval must be >= 0";
  if (verify_interval < 1) return "verify interval must be >= 1";
  if (!(max_box_jump > 0)) return "max box jump must be > 0";
  if (!(max_scale_change > 0)) return "max scale change must be > 0";
  if (refine_iterations < 0 || refine_iterations > 10) return "refine iterations must be in 0..10";
  return {};
}

FaceTracker::FaceTracker(const FaceTrackerOptions& options,
                         std::unique_ptr<detection::FaceDetector> detector,
                         std::unique_ptr<landmarks::LandmarkTracker> landmarks,
                         std::unique_ptr<detection::FaceVerifier> verifier)
    : options_(options),
      detector_(std::move(detector)),
      landmarks_(std::move(landmarks)),
      verifier_(std::move(verifier)) {
  if (std::string error = options.Check(); !error.empty())
    throw std::invalid_argument("tracker options: " + error);
  if (!detector_ || !landmarks_ || !verifier_)
    throw std::invalid_argument("FaceTracker needs a detector, a landmark tracker and a verifier");
}

FaceTracker::~FaceTracker() = default;

void FaceTracker::Reset() {
  next_box_.reset();
  last_seen_.reset();
  frames_since_detection_ = 0;
  frames_since_verification_ = 0;
}

BoxedShape FitFromDetection(const landmarks::LandmarkTracker& model, const Image& image,
                            const Box& detection_box, int refine_iterations) {
  BoxedShape fit{detection_box, model.FitFromBox(image, detection_box)};
  for (int i = 0; i < refine_iterations; ++i) {
    fit.box = model.BoxFromShape(fit.landmarks);
    fit.landmarks = model.FitFromBox(image, fit.box);
  }
  return fit;
}

bool FaceTracker::DetectAndFit(const Image& image, TrackRecord* record) {
  ++stats_.detections;
  frames_since_detection_ = 0;
  const std::vector<detection::Detection> found = detector_->Detect(image);
  int chosen = -1;
  if (last_seen_ && options_.face.rule == detection::FaceChoice::Rule::kLargest) {
    chosen = detection::NearestFace(found, *last_seen_);
  } else {
    chosen = detection::ChooseFace(found, options_.face);
  }
  if (chosen < 0) return false;
  const detection::Detection& d = found[static_cast<std::size_t>(chosen)];
  const BoxedShape fit = FitFromDetection(*landmarks_, image, d.box, options_.refine_iterations);
  record->face_box = fit.box;
  record->landmarks = fit.landmarks;
  record->box_source = BoxSource::kDetected;
  fitted_box_ = landmarks_->BoxFromShape(record->landmarks);
  // A detection is verified like a tracked box, so a Haar false positive on a wall does not
  // start a track.
  ++stats_.verifications;
  const double score = verifier_->Score(image, record->face_box);
  if (score < options_.loss_score) return false;
  // Only a detection that passes replaces the track's score; a rejected one must not make the
  // track that may continue this frame look lost.
  frames_since_verification_ = 0;
  last_score_ = score;
  return true;
}

bool FaceTracker::TrackFromPrevious(const Image& image, TrackRecord* record) {
  ++stats_.tracked;
  record->face_box = *next_box_;
  record->landmarks = landmarks_->FitFromBox(image, record->face_box);
  record->box_source = BoxSource::kTracked;

  fitted_box_ = landmarks_->BoxFromShape(record->landmarks);
  const Box& fitted_box = fitted_box_;
  const Box& start_box = record->face_box;
  const double side = std::max(start_box.width, 1.0);
  const bool jumped =
      Distance(fitted_box.Center(), start_box.Center()) > options_.max_box_jump * side ||
      std::abs(fitted_box.width / side - 1.0) > options_.max_scale_change;
  if (jumped || ++frames_since_verification_ >= options_.verify_interval) {
    ++stats_.verifications;
    frames_since_verification_ = 0;
    last_score_ = verifier_->Score(image, fitted_box);
  }
  if (last_score_ >= options_.loss_score) return true;
  ++stats_.losses;
  return false;
}

TrackRecord FaceTracker::Track(const Frame& frame) {
  ++stats_.frames;
  TrackRecord record;
  record.frame = frame.index;
  record.timestamp_s = frame.timestamp_s;
  const Image& image = frame.image;

  bool ok = false;
  bool detected = false;
  if (next_box_) {
    const bool redetect_due =
        options_.redetect_interval > 0 && frames_since_detection_ + 1 >= options_.redetect_interval;
    if (redetect_due) {
      detected = true;
      ok = DetectAndFit(image, &record);
    } else {
      ++frames_since_detection_;
    }
    // A scheduled detection that finds nothing does not end a track that still verifies.
    if (!ok) ok = TrackFromPrevious(image, &record);
  }
  if (!ok && !detected) ok = DetectAndFit(image, &record);

  if (!ok) {
    ++stats_.no_face;
    next_box_.reset();
    record.success = false;
    record.confidence = 0.0;
    record.box_source = BoxSource::kNone;
    record.face_box = {};
    record.landmarks = {};
    return record;
  }
  record.success = true;
  record.confidence = detection::ScoreToConfidence(last_score_);
  next_box_ = fitted_box_;
  last_seen_ = BoundingBox(record.landmarks).Center();
  return record;
}

}  // namespace avp::tracking

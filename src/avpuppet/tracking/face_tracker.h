// Following one face through a sequence of frames: detect once, then track.
//
// Per frame:
//  1. If there is a track, the box comes from the previous frame's landmarks
//     (LandmarkTracker::BoxFromShape) and the landmarks are fitted from it: no detection.
//  2. The result is checked. A cheap geometric test runs on every frame (the face box may not
//     jump by more than max_box_jump of its size, nor change scale by more than max_scale_change,
//     between frames); the appearance test (FaceVerifier: the HOG face filters scored at the new
//     box) runs every verify_interval frames and whenever the geometry test fails. A verifier
//     score below loss_score means the face is lost.
//  3. Detection runs on the first frame, after a loss, and every redetect_interval frames if
//     asked. After a detection the landmarks are refined refine_iterations times by refitting
//     from the box of the fitted shape, which moves any detector's box into the landmark
//     model's own convention.
//
// Confidence: ScoreToConfidence of the last verifier score (see detection/face_verifier.h);
// between verifications it is carried over. success = false means no face was found on this
// frame; its landmarks are not set.
//
// Thread safety: one thread at a time; a FaceTracker holds per-sequence state.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "avpuppet/core/types.h"
#include "avpuppet/detection/face_detector.h"
#include "avpuppet/detection/face_verifier.h"
#include "avpuppet/landmarks/landmark_tracker.h"

namespace avp::tracking {

struct FaceTrackerOptions {
  // Detect again every N frames even when tracking is fine (0: only on the first frame and
  // after a loss).
  int redetect_interval = 0;
  // Run the appearance test every N tracked frames (1: every frame). It costs about as much as
  // the landmark fit itself; a jump in the geometry triggers it at once whatever N is.
  int verify_interval = 5;
  // Verifier score (SVM margin) below which the face counts as lost.
  double loss_score = -1.0;
  // Geometric plausibility between consecutive frames, fractions of the face box size.
  double max_box_jump = 0.25;
  double max_scale_change = 0.2;
  // Refits from the fitted shape's own box after a detection.
  int refine_iterations = 1;
  // Which face to follow when detection finds several. After a loss, the face nearest the last
  // track is taken unless the rule names a point or side.
  detection::FaceChoice face;

  std::string Check() const;
};

// Counters for a summary line and for tests of the tracker logic.
struct TrackerStats {
  int frames = 0;
  int tracked = 0;     // frames whose box came from the previous landmarks
  int detections = 0;  // detector runs
  int verifications = 0;
  int losses = 0;   // tracks ended by the loss test
  int no_face = 0;  // frames with success = 0
};

// Fits landmarks from a detector's box, then refits `refine_iterations` times from the box of
// the fitted shape (the landmark model's own convention). Returns the final box and shape.
struct BoxedShape {
  Box box;
  Shape68 landmarks;
};
BoxedShape FitFromDetection(const landmarks::LandmarkTracker& model, const Image& image,
                            const Box& detection_box, int refine_iterations);

class FaceTracker {
 public:
  FaceTracker(const FaceTrackerOptions& options, std::unique_ptr<detection::FaceDetector> detector,
              std::unique_ptr<landmarks::LandmarkTracker> landmarks,
              std::unique_ptr<detection::FaceVerifier> verifier);
  ~FaceTracker();

  TrackRecord Track(const Frame& frame);
  // Forgets the current face: the next frame is detected afresh.
  void Reset();
  const TrackerStats& Stats() const { return stats_; }

 private:
  // Each returns whether the fitted face passed the loss test.
  bool DetectAndFit(const Image& image, TrackRecord* record);
  bool TrackFromPrevious(const Image& image, TrackRecord* record);

  FaceTrackerOptions options_;
  std::unique_ptr<detection::FaceDetector> detector_;
  std::unique_ptr<landmarks::LandmarkTracker> landmarks_;
  std::unique_ptr<detection::FaceVerifier> verifier_;

  // BoxFromShape of the last fitted landmarks of the current track: where the next frame's fit
  // starts. Empty when there is no track.
  std::optional<Box> next_box_;
  Box fitted_box_;  // BoxFromShape of the landmarks the current frame's fit produced
  std::optional<Point2> last_seen_;  // centre of the last face, survives a loss
  int frames_since_detection_ = 0;
  int frames_since_verification_ = 0;
  double last_score_ = 0.0;
  TrackerStats stats_;
};

}  // namespace avp::tracking

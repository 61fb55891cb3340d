// The tracker's logic against scripted detector, landmark model and verifier: when it detects,
// when it tracks, and what it reports when the face goes away and comes back.
#include "avpuppet/tracking/face_tracker.h"

#include <gtest/gtest.h>

#include <deque>

#include "avpuppet/core/geometry.h"

namespace avp::tracking {
namespace {

// A face is a square; its "landmarks" are 68 points spread over the square, so that the box of
// the shape is the square itself.
Shape68 SquareShape(const Box& b) {
  Shape68 s;
  for (int i = 0; i < kLandmarkCount; ++i)
    s[i] = {b.left + b.width * (i % 9) / 8.0, b.top + b.height * (i / 9) / 7.0};
  return s;
}

struct World {
  std::optional<Box> face;   // where the face is in the current frame; nullopt: no face
  std::optional<Box> decoy;  // if set, the detector reports this (a false positive) instead
  int detector_runs = 0;
};

class FakeDetector : public detection::FaceDetector {
 public:
  explicit FakeDetector(World* w) : w_(w) {}
  std::vector<detection::Detection> Detect(const Image&) override {
    ++w_->detector_runs;
    if (w_->decoy) return {{*w_->decoy, 1.0, detection::DetectorBackend::kHaar}};
    if (!w_->face) return {};
    // The detector's box is offset from the landmark model's ideal box (as Haar's is).
    Box b = *w_->face;
    b.top -= 0.1 * b.height;
    return {{b, 1.0, detection::DetectorBackend::kHog}};
  }

 private:
  World* w_;
};

// Converges on the true face only if the start box overlaps it well, like a real model.
class FakeLandmarks : public landmarks::LandmarkTracker {
 public:
  explicit FakeLandmarks(World* w) : w_(w) {}
  Shape68 FitFromBox(const Image&, const Box& box) const override {
    if (w_->face && IntersectionOverUnion(box, *w_->face) > 0.3) return SquareShape(*w_->face);
    return SquareShape(box);  // no face there: the mean shape in the box
  }
  Box BoxFromShape(const Shape68& shape) const override { return BoundingBox(shape); }

 private:
  World* w_;
};

class FakeVerifier : public detection::FaceVerifier {
 public:
  explicit FakeVerifier(World* w, int* runs) : w_(w), runs_(runs) {}
  double Score(const Image&, const Box& box) override {
    ++*runs_;
    return w_->face && IntersectionOverUnion(box, *w_->face) > 0.5 ? 1.0 : -2.0;
  }

 private:
  World* w_;
  int* runs_;
};

class FaceTrackerTest : public ::testing::Test {
 protected:
  FaceTracker Make(FaceTrackerOptions o = {}) {
    return FaceTracker(o, std::make_unique<FakeDetector>(&world_),
                       std::make_unique<FakeLandmarks>(&world_),
                       std::make_unique<FakeVerifier>(&world_, &verifier_runs_));
  }
  TrackRecord Step(FaceTracker& t) {
    Frame f;
    f.index = index_++;
    f.timestamp_s = f.index / 25.0;
    return t.Track(f);
  }
  World world_;
  int verifier_runs_ = 0;
  int index_ = 0;
};

TEST_F(FaceTrackerTest, DetectsOnceThenTracksAMovingFace) {
  world_.face = Box{100, 100, 80, 80};
  FaceTracker t = Make();
  for (int i = 0; i < 20; ++i) {
    const TrackRecord r = Step(t);
    ASSERT_TRUE(r.success) << "frame " << i;
    EXPECT_EQ(r.box_source, i == 0 ? BoxSource::kDetected : BoxSource::kTracked);
    EXPECT_NEAR(r.landmarks[0].x, world_.face->left, 1e-9);
    world_.face->left += 5;  // slow motion: the previous box still overlaps
  }
  EXPECT_EQ(world_.detector_runs, 1);
  EXPECT_EQ(t.Stats().tracked, 19);
  EXPECT_GT(t.Stats().frames, 0);
}

TEST_F(FaceTrackerTest, RefinementMovesTheDetectorBoxToTheModelsConvention) {
  world_.face = Box{100, 100, 80, 80};
  FaceTracker t = Make();
  const TrackRecord r = Step(t);
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.face_box, *world_.face);  // not the detector's raised box
}

TEST_F(FaceTrackerTest, ReportsNoFaceWhenTheFaceLeavesAndRedetectsWhenItReturns) {
  world_.face = Box{100, 100, 80, 80};
  FaceTrackerOptions o;
  o.verify_interval = 1;
  FaceTracker t = Make(o);
  ASSERT_TRUE(Step(t).success);
  ASSERT_TRUE(Step(t).success);
  world_.face.reset();
  const TrackRecord gone = Step(t);
  EXPECT_FALSE(gone.success);
  EXPECT_EQ(gone.confidence, 0.0);
  EXPECT_EQ(gone.box_source, BoxSource::kNone);
  EXPECT_EQ(gone.landmarks, Shape68{});  // nothing invented
  EXPECT_EQ(t.Stats().losses, 1);
  EXPECT_FALSE(Step(t).success);
  world_.face = Box{300, 50, 90, 90};  // back, elsewhere
  const TrackRecord back = Step(t);
  ASSERT_TRUE(back.success);
  EXPECT_EQ(back.box_source, BoxSource::kDetected);
  EXPECT_NEAR(back.landmarks[0].x, 300, 1e-9);
  EXPECT_EQ(t.Stats().no_face, 2);
}

TEST_F(FaceTrackerTest, ByDefaultAVanishedFaceIsNoticedWithinTheVerifyInterval) {
  world_.face = Box{100, 100, 80, 80};
  FaceTracker t = Make();
  for (int i = 0; i < 7; ++i) ASSERT_TRUE(Step(t).success);
  world_.face.reset();  // gone without a jump: the shape stays where it was
  int stale = 0;
  while (Step(t).success) ASSERT_LT(++stale, FaceTrackerOptions{}.verify_interval);
  EXPECT_EQ(t.Stats().losses, 1);
}

TEST_F(FaceTrackerTest, AJumpTriggersVerificationEvenBetweenScheduledChecks) {
  world_.face = Box{100, 100, 80, 80};
  FaceTrackerOptions o;
  o.verify_interval = 1000;  // effectively never on schedule
  FaceTracker t = Make(o);
  ASSERT_TRUE(Step(t).success);
  const int after_detection = verifier_runs_;
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(Step(t).success);
  EXPECT_EQ(verifier_runs_, after_detection);  // smooth tracking: no checks
  world_.face->left += 40;                     // half a face in one frame: the shape jumps
  ASSERT_TRUE(Step(t).success);
  EXPECT_EQ(verifier_runs_, after_detection + 1);
}

TEST_F(FaceTrackerTest, ScheduledRedetectionRunsEveryNFrames) {
  world_.face = Box{100, 100, 80, 80};
  FaceTrackerOptions o;
  o.redetect_interval = 5;
  FaceTracker t = Make(o);
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(Step(t).success);
  EXPECT_EQ(world_.detector_runs, 4);  // frames 0, 5, 10, 15
}

TEST_F(FaceTrackerTest, ARejectedScheduledDetectionLeavesAGoodTrackAlone) {
  world_.face = Box{100, 100, 80, 80};
  FaceTrackerOptions o;
  o.redetect_interval = 3;
  FaceTracker t = Make(o);
  ASSERT_TRUE(Step(t).success);
  world_.decoy = Box{300, 300, 60, 60};  // the detector now sees only a wall
  for (int i = 0; i < 6; ++i) {
    const TrackRecord r = Step(t);
    ASSERT_TRUE(r.success) << "frame " << i;
    EXPECT_EQ(r.box_source, BoxSource::kTracked);
    EXPECT_NEAR(r.landmarks[0].x, world_.face->left, 1e-9);
  }
  EXPECT_EQ(world_.detector_runs, 3);  // frames 0, 3, 6
  EXPECT_EQ(t.Stats().losses, 0);
}

TEST_F(FaceTrackerTest, RejectsBadOptions) {
  FaceTrackerOptions o;
  o.verify_interval = 0;
  EXPECT_FALSE(o.Check().empty());
  EXPECT_THROW(Make(o), std::invalid_argument);
}

}  // namespace
}  // namespace avp::tracking

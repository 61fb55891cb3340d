// Landmark review folders: the files round-trip, corrections are tied to their review, and bad
// corrections are refused with the item named.
#include "avpuppet/personal/landmark_review.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/video/image_io.h"

namespace avp::personal {
namespace {

namespace fs = std::filesystem;

// A face-like ring of 68 points in a 100 x 120 crop.
Shape68 RingShape(double shift = 0.0) {
  Shape68 s;
  for (int k = 0; k < kLandmarkCount; ++k)
    s[k] = {50 + 25 * std::cos(k * 0.0924) + shift, 60 + 30 * std::sin(k * 0.0924)};
  return s;
}

LandmarkReview WriteReview(const fs::path& dir, int items) {
  fs::create_directories(dir / "frames");
  LandmarkReview review;
  review.inputs = {"a.mp4", "b.mp4"};
  for (int i = 0; i < items; ++i) {
    ReviewItem item;
    item.id = "frame-00" + std::to_string(i + 1);
    item.input = review.inputs[std::size_t(i % 2)];
    item.frame = 10 * i + 3;
    item.timestamp_s = item.frame / 25.0;
    item.image = "frames/" + item.id + ".png";
    item.origin = {120.0 + i, 40.0};
    item.reason = i == 0 ? "low confidence" : "coverage";
    item.confidence = 0.3 + 0.1 * i;
    item.residual_z = 1.5 * i - 1;
    item.tracked = RingShape();
    Image crop(100, 120, 3);
    for (int y = 0; y < crop.height(); ++y)
      for (int x = 0; x < crop.width() * 3; ++x)
        crop.row(y)[x] = std::uint8_t((x + 3 * y + i) % 251);
    video::SaveImage(dir / item.image, crop);
    review.items.push_back(item);
  }
  WriteLandmarkReview(dir, &review);
  return review;
}

void ExpectNear(const Shape68& a, const Shape68& b, double tolerance) {
  for (int k = 0; k < kLandmarkCount; ++k) {
    EXPECT_NEAR(a[k].x, b[k].x, tolerance) << k;
    EXPECT_NEAR(a[k].y, b[k].y, tolerance) << k;
  }
}

TEST(LandmarkReview, RoundTrips) {
  testing::TempDir dir;
  const LandmarkReview written = WriteReview(dir.path(), 3);
  ASSERT_FALSE(written.digest.empty());
  const LandmarkReview read = ReadLandmarkReview(dir.path());
  EXPECT_EQ(read.digest, written.digest);
  EXPECT_EQ(read.inputs, written.inputs);
  ASSERT_EQ(read.items.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const ReviewItem &a = read.items[i], &b = written.items[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.input, b.input);
    EXPECT_EQ(a.frame, b.frame);
    EXPECT_EQ(a.image, b.image);
    EXPECT_EQ(a.origin, b.origin);
    EXPECT_EQ(a.reason, b.reason);
    EXPECT_DOUBLE_EQ(a.confidence, b.confidence);
    ExpectNear(a.tracked, b.tracked, 0.005);  // stored to hundredths of a pixel
  }
  EXPECT_NE(read.Find("frame-002"), nullptr);
  EXPECT_EQ(read.Find("frame-009"), nullptr);
}

TEST(LandmarkReview, CorrectionsRoundTripAndLoadAsTrainingFrames) {
  testing::TempDir dir;
  const LandmarkReview review = WriteReview(dir.path(), 3);
  EXPECT_TRUE(ReadLandmarkCorrections(dir.path(), review).items.empty());  // none yet
  LandmarkCorrections c{review.digest, {}};
  c.items["frame-001"] = {ReviewDecision::kCorrected, RingShape(2.5)};
  c.items["frame-002"] = {ReviewDecision::kRejected, {}};
  c.items["frame-003"] = {ReviewDecision::kAccepted, RingShape()};
  WriteLandmarkCorrections(dir.path(), review, c);
  const LandmarkCorrections read = ReadLandmarkCorrections(dir.path(), review);
  ASSERT_EQ(read.items.size(), 3u);
  EXPECT_EQ(read.items.at("frame-001").decision, ReviewDecision::kCorrected);
  ExpectNear(read.items.at("frame-001").points, RingShape(2.5), 0.005);
  EXPECT_EQ(read.items.at("frame-002").decision, ReviewDecision::kRejected);

  const ReviewedFrames frames = LoadReviewedFrames(dir.path());
  EXPECT_EQ(frames.corrected, 1);
  EXPECT_EQ(frames.accepted, 1);
  ASSERT_EQ(frames.frames.size(), 2u);
  EXPECT_EQ(frames.frames[0].input, "a.mp4");
  EXPECT_EQ(frames.frames[0].frame, 3);
  EXPECT_EQ(frames.frames[0].crop.width(), 100);
  EXPECT_EQ(frames.frames[0].crop.height(), 120);
  EXPECT_EQ(frames.frames[0].crop.row(7)[5], std::uint8_t((5 + 21) % 251));
  ExpectNear(frames.frames[0].shape, RingShape(2.5), 0.005);
  ASSERT_EQ(frames.rejected.size(), 1u);
  EXPECT_EQ(frames.rejected[0], std::make_pair(std::string("b.mp4"), 13));
}

TEST(LandmarkReview, BadCorrectionsAreRefusedWithTheItemNamed) {
  testing::TempDir dir;
  const LandmarkReview review = WriteReview(dir.path(), 2);
  const auto message = [&](const LandmarkCorrections& c) {
    try {
      WriteLandmarkCorrections(dir.path(), review, c);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  LandmarkCorrections unknown{review.digest,
                              {{"frame-077", {ReviewDecision::kAccepted, RingShape()}}}};
  EXPECT_NE(message(unknown).find("unknown item frame-077"), std::string::npos);
  LandmarkCorrections other{"0123456789abcdef", {}};
  EXPECT_NE(message(other).find("another review"), std::string::npos);
  Shape68 slip = RingShape();
  slip[landmark::kRightMouthCorner] = {400, 60};  // dragged far off the face
  LandmarkCorrections far{review.digest, {{"frame-002", {ReviewDecision::kCorrected, slip}}}};
  EXPECT_NE(message(far).find("frame-002: landmark 48 lies far outside the face"),
            std::string::npos);
  slip[landmark::kRightMouthCorner] = {std::nan(""), 60};
  far.items["frame-002"].points = slip;
  EXPECT_NE(message(far).find("frame-002"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir.path() / "landmark_corrections.json"));  // nothing was written

  // A hand-edited file: a bad decision, a short landmark list.
  const auto read_error = [&](const std::string& text) {
    std::ofstream(dir.path() / "landmark_corrections.json") << text;
    try {
      ReadLandmarkCorrections(dir.path(), review);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string head =
      R"({"format": "avpuppet-landmark-corrections", "version": 1, "review": ")" + review.digest +
      R"(", "items": )";
  EXPECT_NE(read_error(head + R"({"frame-001": {"decision": "maybe"}}})")
                .find("item frame-001: decision must be corrected, accepted or rejected"),
            std::string::npos);
  EXPECT_NE(read_error(head + R"({"frame-001": {"decision": "accepted", "points": [[1, 2]]}}})")
                .find("item frame-001: needs 68 landmarks"),
            std::string::npos);
  EXPECT_NE(read_error("{").find("not valid JSON"), std::string::npos);
  EXPECT_EQ(read_error(head + R"({"frame-001": {"decision": "rejected"}}})"), "no error");
}

TEST(LandmarkReview, AFolderWithoutAReviewIsNamed) {
  testing::TempDir dir;
  try {
    LoadReviewedFrames(dir.path());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no landmark_review.json"), std::string::npos);
  }
}

}  // namespace
}  // namespace avp::personal

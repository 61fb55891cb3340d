#include "avpuppet/detection/face_detector.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/detection/face_verifier.h"
#include "avpuppet/io/pts.h"
#include "avpuppet/video/image_io.h"

namespace avp::detection {
namespace {

namespace fs = std::filesystem;

struct LabelledFace {
  Image image;
  Shape68 truth;
};

std::vector<LabelledFace> LoadHelenTest() {
  std::vector<LabelledFace> faces;
  const auto data = FindDataDir();
  if (!data) return faces;
  std::vector<fs::path> pts;
  for (const auto& e : fs::directory_iterator(*data / "faces300w" / "test" / "helen"))
    if (e.path().extension() == ".pts") pts.push_back(e.path());
  std::sort(pts.begin(), pts.end());
  for (const fs::path& p : pts)
    faces.push_back({video::LoadImage(fs::path(p).replace_extension(".jpg")), io::ReadPts(p)});
  return faces;
}

double DetectionRate(FaceDetector& detector, const std::vector<LabelledFace>& faces) {
  int found = 0;
  for (const LabelledFace& f : faces) {
    const std::vector<Detection> dets = detector.Detect(f.image);
    found += std::any_of(dets.begin(), dets.end(),
                         [&](const Detection& d) { return BoxMatchesShape(d.box, f.truth); });
  }
  return static_cast<double>(found) / static_cast<double>(faces.size());
}

std::vector<Detection> DetectionsOnBlank(const Image& image) {
  DetectorOptions options;
  return FaceDetector::Create(options)->Detect(image);
}

class HelenTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { faces_ = new std::vector<LabelledFace>(LoadHelenTest()); }
  static void TearDownTestSuite() { delete faces_; }
  void SetUp() override {
    if (faces_->empty()) GTEST_SKIP() << "shared data (faces300w/test/helen) not found";
  }
  static std::vector<LabelledFace>* faces_;
};
std::vector<LabelledFace>* HelenTest::faces_ = nullptr;

TEST_F(HelenTest, CombinedDetectorFindsMoreFacesThanEitherBackend) {
  DetectorOptions options;
  options.backend = DetectorBackend::kHog;
  const double hog = DetectionRate(*FaceDetector::Create(options), *faces_);
  options.backend = DetectorBackend::kHaar;
  const double haar = DetectionRate(*FaceDetector::Create(options), *faces_);
  options.backend = DetectorBackend::kHogThenHaar;
  const double both = DetectionRate(*FaceDetector::Create(options), *faces_);
  RecordProperty("hog", std::to_string(hog));
  RecordProperty("haar", std::to_string(haar));
  RecordProperty("combined", std::to_string(both));
  std::printf("detection rate on %zu helen test faces: hog %.3f, haar %.3f, hog+haar %.3f\n",
              faces_->size(), hog, haar, both);
  EXPECT_GT(both, hog);
  EXPECT_GT(both, haar);
  EXPECT_GE(both, 0.95);
}

TEST_F(HelenTest, VerifierSeparatesFacesFromShiftedBoxes) {
  DetectorOptions options;
  options.backend = DetectorBackend::kHog;
  auto detector = FaceDetector::Create(options);
  auto verifier = FaceVerifier::Create();
  int faces = 0, faces_accepted = 0, shifted = 0, shifted_accepted = 0;
  for (const LabelledFace& f : *faces_) {
    const std::vector<Detection> dets = detector->Detect(f.image);
    if (dets.empty()) continue;
    const Box& b = dets.front().box;
    ++faces;
    faces_accepted += verifier->Score(f.image, b) > -1.0;
    // Boxes on the background: the corners of these crops (twice the face's extent) hold
    // hair, clothes and scenery. Only corners clear of the annotated face count.
    const Box extent = BoundingBox(f.truth);
    const double side = 0.3 * std::min(f.image.width(), f.image.height());
    for (const Box& corner : {Box{0, 0, side, side}, Box{f.image.width() - side, 0, side, side},
                              Box{0, f.image.height() - side, side, side},
                              Box{f.image.width() - side, f.image.height() - side, side, side}}) {
      if (IntersectionOverUnion(corner, extent) > 0.0) continue;
      ++shifted;
      shifted_accepted += verifier->Score(f.image, corner) > -1.0;
    }
  }
  ASSERT_GT(faces, 50);
  ASSERT_GT(shifted, 10);
  const double tpr = double(faces_accepted) / faces, fpr = double(shifted_accepted) / shifted;
  std::printf("verifier at -1.0: accepts %.3f of %d detected faces, %.3f of %d background boxes\n",
              tpr, faces, fpr, shifted);
  EXPECT_GE(tpr, 0.97);
  EXPECT_LE(fpr, 0.10);
}

TEST(IsNearlyUniform, TellsBlankFramesFromPictures) {
  Image grey(64, 48, 3);
  std::fill(grey.data(), grey.data() + grey.stride() * 48, std::uint8_t{128});
  EXPECT_TRUE(IsNearlyUniform(grey));
  EXPECT_TRUE(DetectionsOnBlank(grey).empty());
  Image ramp = grey;
  for (int y = 0; y < ramp.height(); ++y)
    for (int x = 0; x < static_cast<int>(ramp.stride()); ++x)
      ramp.row(y)[x] = static_cast<std::uint8_t>(2 * x / 3);
  EXPECT_FALSE(IsNearlyUniform(ramp));
  EXPECT_TRUE(IsNearlyUniform(Image{}));
}

TEST(FaceChoice, ParsesRulesAndRejectsNonsense) {
  EXPECT_EQ(FaceChoice::Parse("largest").rule, FaceChoice::Rule::kLargest);
  EXPECT_EQ(FaceChoice::Parse("leftmost").rule, FaceChoice::Rule::kLeftmost);
  const FaceChoice p = FaceChoice::Parse("120.5,80");
  EXPECT_EQ(p.rule, FaceChoice::Rule::kNearestPoint);
  EXPECT_DOUBLE_EQ(p.point.x, 120.5);
  EXPECT_DOUBLE_EQ(p.point.y, 80);
  EXPECT_THROW(FaceChoice::Parse("biggest"), std::invalid_argument);
  EXPECT_THROW(FaceChoice::Parse("1,x"), std::invalid_argument);
}

TEST(FaceChoice, PicksByRule) {
  std::vector<Detection> dets = {{{0, 0, 50, 50}, 1.0, DetectorBackend::kHog},
                                 {{200, 0, 80, 80}, 0.5, DetectorBackend::kHog},
                                 {{100, 100, 60, 60}, 0.2, DetectorBackend::kHog}};
  EXPECT_EQ(ChooseFace(dets, FaceChoice::Parse("largest")), 1);
  EXPECT_EQ(ChooseFace(dets, FaceChoice::Parse("leftmost")), 0);
  EXPECT_EQ(ChooseFace(dets, FaceChoice::Parse("rightmost")), 1);
  EXPECT_EQ(ChooseFace(dets, FaceChoice::Parse("130,120")), 2);
  EXPECT_EQ(ChooseFace({}, FaceChoice{}), -1);
}

TEST(DetectorOptions, RejectsBadValues) {
  DetectorOptions o;
  EXPECT_TRUE(o.Check().empty());
  o.hog.upsample = 7;
  EXPECT_FALSE(o.Check().empty());
  EXPECT_THROW(FaceDetector::Create(o), std::invalid_argument);
  EXPECT_THROW(ParseDetectorBackend("mtcnn"), std::invalid_argument);
  EXPECT_EQ(ParseDetectorBackend(ToString(DetectorBackend::kHogThenHaar)),
            DetectorBackend::kHogThenHaar);
}

}  // namespace
}  // namespace avp::detection

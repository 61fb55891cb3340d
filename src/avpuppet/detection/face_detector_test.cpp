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

}  // namespace
}  // namespace avp::detection

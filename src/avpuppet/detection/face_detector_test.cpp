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

// Every face's detections, in the order of `faces`.
std::vector<std::vector<Detection>> DetectAll(FaceDetector& detector,
                                              const std::vector<LabelledFace>& faces) {
  std::vector<std::vector<Detection>> found;
  found.reserve(faces.size());
  for (const LabelledFace& f : faces) found.push_back(detector.Detect(f.image));
  return found;
}

double DetectionRate(const std::vector<std::vector<Detection>>& found,
                     const std::vector<LabelledFace>& faces) {
  int matched = 0;
  for (std::size_t k = 0; k < faces.size(); ++k)
    matched += std::any_of(found[k].begin(), found[k].end(), [&](const Detection& d) {
      return BoxMatchesShape(d.box, faces[k].truth);
    });
  return static_cast<double>(matched) / static_cast<double>(faces.size());
}

DetectorOptions Backend(DetectorBackend backend) {
  DetectorOptions options;
  options.backend = backend;
  return options;
}

class HelenTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { faces_ = new std::vector<LabelledFace>(LoadHelenTest()); }
  static void TearDownTestSuite() {
    delete faces_;
    delete hog_;
    hog_ = nullptr;
  }
  void SetUp() override {
    if (faces_->empty()) GTEST_SKIP() << "shared data (faces300w/test/helen) not found";
  }
  // The HOG detector's detections of every face, found once for the tests that need them (a
  // pass over these large images takes seconds).
  static const std::vector<std::vector<Detection>>& Hog() {
    if (!hog_)
      hog_ = new std::vector<std::vector<Detection>>(
          DetectAll(*FaceDetector::Create(Backend(DetectorBackend::kHog)), *faces_));
    return *hog_;
  }
  static std::vector<LabelledFace>* faces_;
  static std::vector<std::vector<Detection>>* hog_;
};
std::vector<LabelledFace>* HelenTest::faces_ = nullptr;
std::vector<std::vector<Detection>>* HelenTest::hog_ = nullptr;

TEST_F(HelenTest, CombinedDetectorFindsMoreFacesThanEitherBackend) {
  const double hog = DetectionRate(Hog(), *faces_);
  const double haar = DetectionRate(
      DetectAll(*FaceDetector::Create(Backend(DetectorBackend::kHaar)), *faces_), *faces_);
  const double both = DetectionRate(
      DetectAll(*FaceDetector::Create(Backend(DetectorBackend::kHogThenHaar)), *faces_), *faces_);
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
  auto verifier = FaceVerifier::Create();
  int faces = 0, faces_accepted = 0, shifted = 0, shifted_accepted = 0;
  for (std::size_t k = 0; k < faces_->size(); ++k) {
    const LabelledFace& f = (*faces_)[k];
    const std::vector<Detection>& dets = Hog()[k];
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

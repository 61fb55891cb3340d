#include "avpuppet/landmarks/ert_model.h"

#include <dlib/image_processing/shape_predictor.h>
#include <dlib/opencv/cv_image.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/detection/face_detector.h"
#include "avpuppet/io/pts.h"
#include "avpuppet/landmarks/landmark_tracker.h"
#include "avpuppet/video/image_io.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::landmarks {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> HelenImages() {
  std::vector<fs::path> out;
  const auto data = FindDataDir();
  if (!data) return out;
  for (const auto& e : fs::directory_iterator(*data / "faces300w" / "test" / "helen"))
    if (e.path().extension() == ".jpg") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ErtModel, MatchesDlibShapePredictorOnRealFaces) {
  const auto images = HelenImages();
  if (images.empty()) GTEST_SKIP() << "shared data (faces300w/test/helen) not found";
  const ErtModel model = ErtModel::Load(kDefaultErtModel);
  dlib::shape_predictor reference;
  dlib::deserialize(kDefaultErtModel) >> reference;
  auto detector = detection::FaceDetector::Create({});

  int compared = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < images.size() && compared < 30; ++i) {
    const Image image = video::LoadImage(images[i]);
    const auto dets = detector->Detect(image);
    if (dets.empty()) continue;
    // An integer box, so dlib and ErtModel see the same rectangle.
    const Box b{std::round(dets[0].box.left), std::round(dets[0].box.top),
                std::round(dets[0].box.width), std::round(dets[0].box.height)};
    const Shape68 ours = model.Predict(image, b);
    cv::Mat mat = video::AsMat(image);
    const dlib::full_object_detection theirs = reference(
        dlib::cv_image<dlib::bgr_pixel>(mat),
        dlib::rectangle(long(b.left), long(b.top), long(b.Right() - 1), long(b.Bottom() - 1)));
    for (int k = 0; k < kLandmarkCount; ++k) {
      const auto& p = theirs.part(static_cast<unsigned long>(k));
      worst = std::max(
          {worst, std::abs(ours[k].x - double(p.x())), std::abs(ours[k].y - double(p.y()))});
    }
    ++compared;
  }
  ASSERT_GE(compared, 20);
  // dlib rounds its output to whole pixels; ours keeps the fraction.
  EXPECT_LE(worst, 0.5 + 1e-3);
}

}  // namespace
}  // namespace avp::landmarks

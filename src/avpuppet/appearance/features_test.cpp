#include "avpuppet/appearance/features.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <random>

#include "avpuppet/appearance/eyelids.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::appearance {
namespace {

// A face-sized arrangement of the points the crops use, outer eye corners 100 px apart.
Shape68 Face(double cx, double cy, double scale, double roll) {
  Shape68 s;
  const auto put = [&](int i, double x, double y) {
    const double c = std::cos(roll), n = std::sin(roll);
    s[i] = {cx + scale * (c * x - n * y), cy + scale * (n * x + c * y)};
  };
  using namespace landmark;
  put(kRightEyeOuterCorner, -50, -40), put(kRightEyeInnerCorner, -15, -40);
  put(kLeftEyeInnerCorner, 15, -40), put(kLeftEyeOuterCorner, 50, -40);
  put(kRightUpperLidFirst, -40, -45), put(kRightUpperLidLast, -25, -45);
  put(kRightLowerLidFirst, -25, -35), put(kRightLowerLidLast, -40, -35);
  put(kLeftUpperLidFirst, 25, -45), put(kLeftUpperLidLast, 40, -45);
  put(kLeftLowerLidFirst, 40, -35), put(kLeftLowerLidLast, 25, -35);
  put(kRightMouthCorner, -25, 40), put(kLeftMouthCorner, 25, 40);
  put(kInnerUpperLipMiddle, 0, 36), put(kInnerLowerLipMiddle, 0, 44);
  return s;
}

// Smooth random texture: a patch cut from it has structure at every DCT frequency we keep.
Image Texture(int size, unsigned seed) {
  cv::Mat noise(size, size, CV_8UC3);
  cv::theRNG().state = seed;
  cv::randu(noise, 0, 255);
  cv::Mat smooth;
  cv::GaussianBlur(noise, smooth, cv::Size(0, 0), 2.5);
  cv::normalize(smooth, smooth, 0, 255, cv::NORM_MINMAX);
  return video::ToImage(smooth);
}

// The image and its landmarks moved by a similarity (scale, roll about the image centre, shift).
Image Warp(const Image& image, double scale, double roll, cv::Point2d shift, int size) {
  const cv::Mat m = cv::getRotationMatrix2D(
      cv::Point2f(float(image.width()) / 2, float(image.height()) / 2), -roll * 180 / M_PI, scale);
  cv::Mat moved = m.clone();
  moved.at<double>(0, 2) += shift.x;
  moved.at<double>(1, 2) += shift.y;
  cv::Mat out;
  cv::warpAffine(video::AsMat(image), out, moved, cv::Size(size, size), cv::INTER_CUBIC);
  return video::ToImage(out);
}

double Correlation(const std::vector<float>& a, const std::vector<float>& b) {
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma /= double(a.size()), mb /= double(b.size());
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    ab += (a[i] - ma) * (b[i] - mb), aa += (a[i] - ma) * (a[i] - ma),
        bb += (b[i] - mb) * (b[i] - mb);
  return ab / std::sqrt(aa * bb);
}

TEST(Features, SameFaceStateGivesSameFeaturesAtAnyScaleAndRoll) {
  const Image base = Texture(600, 1);
  const FaceFeatures reference = ExtractFeatures(base, Face(300, 300, 2.0, 0.0), FeatureOptions{});
  for (const auto& [scale, roll] :
       {std::pair{0.6, 0.3}, std::pair{1.3, -0.25}, std::pair{0.8, 0.0}}) {
    // The face's landmarks follow the same similarity as the pixels.
    const Image moved = Warp(base, scale, roll, {15, -10}, 600);
    const double c = std::cos(roll), s = std::sin(roll);
    const Shape68 face = Face(300 + 15, 300 - 10, 2.0 * scale, 0.0);
    Shape68 warped = face;
    for (int i = 0; i < kLandmarkCount; ++i) {
      const Point2 p = Face(300, 300, 2.0, 0.0)[i];
      warped[i] = {300 + scale * (c * (p.x - 300) - s * (p.y - 300)) + 15,
                   300 + scale * (s * (p.x - 300) + c * (p.y - 300)) - 10};
    }
    const FaceFeatures f = ExtractFeatures(moved, warped, FeatureOptions{});
    for (Region r : {Region::kEyeLeft, Region::kEyeRight, Region::kMouth}) {
      ASSERT_TRUE(f[r].ok) << RegionName(r) << ": " << f[r].reason;
      EXPECT_GT(Correlation(f[r].coefficients, reference[r].coefficients), 0.97)
          << RegionName(r) << " at scale " << scale << ", roll " << roll;
    }
  }
}

TEST(Features, CoefficientCountsFollowTheOptions) {
  const Image image = Texture(400, 2);
  FeatureOptions options;
  FaceFeatures f = ExtractFeatures(image, Face(200, 200, 1.5, 0.1), options);
  EXPECT_EQ(f[Region::kEyeLeft].coefficients.size(), 224u);
  EXPECT_EQ(f[Region::kMouth].coefficients.size(), 168u);
  options.eye.block = 10;
  options.mouth.block = 8;
  f = ExtractFeatures(image, Face(200, 200, 1.5, 0.1), options);
  EXPECT_EQ(f[Region::kEyeRight].coefficients.size(), 99u);
  EXPECT_EQ(f[Region::kMouth].coefficients.size(), 63u);
}

TEST(Features, LeftEyeIsMirrored) {
  // A face whose image is mirrored left-right: its left eye patch equals the original's right.
  const Image image = Texture(400, 3);
  cv::Mat flipped;
  cv::flip(video::AsMat(image), flipped, 1);
  const Shape68 face = Face(200, 200, 1.5, 0.0);
  Shape68 mirrored;
  // Mirroring swaps the eyes and the mouth corners; the lips' middle points stay.
  using namespace landmark;
  const std::vector<std::pair<int, int>> swaps = {{kRightEyeOuterCorner, kLeftEyeOuterCorner},
                                                  {kRightEyeInnerCorner, kLeftEyeInnerCorner},
                                                  {kRightMouthCorner, kLeftMouthCorner},
                                                  {kInnerUpperLipMiddle, kInnerUpperLipMiddle},
                                                  {kInnerLowerLipMiddle, kInnerLowerLipMiddle}};
  for (auto [a, b] : swaps) {
    mirrored[a] = {399 - face[b].x, face[b].y};
    mirrored[b] = {399 - face[a].x, face[a].y};
  }
  std::vector<float> right, left;
  std::string reason;
  const FeatureOptions o;
  ASSERT_TRUE(CropPatch(image, RegionGeometry(face, Region::kEyeRight, o.eye), Region::kEyeRight,
                        o.eye, &right, &reason));
  ASSERT_TRUE(CropPatch(video::ToImage(flipped), RegionGeometry(mirrored, Region::kEyeLeft, o.eye),
                        Region::kEyeLeft, o.eye, &left, &reason));
  EXPECT_GT(Correlation(right, left), 0.99);
}

TEST(Features, RegionsLeavingTheImageOrTooSmallGiveReasons) {
  const Image image = Texture(300, 4);
  // Near the left edge: the right eye's crop (image left) leaves the image.
  FaceFeatures f = ExtractFeatures(image, Face(60, 150, 1.0, 0.0), FeatureOptions{});
  EXPECT_FALSE(f[Region::kEyeRight].ok);
  EXPECT_EQ(f[Region::kEyeRight].reason, "leaves the image");
  EXPECT_TRUE(f[Region::kEyeLeft].ok);
  // A tiny face: eye crops 37.5 units high at 0.3 px/unit are 11 px, under the 15 px minimum.
  f = ExtractFeatures(image, Face(150, 150, 0.3, 0.0), FeatureOptions{});
  EXPECT_FALSE(f[Region::kEyeLeft].ok);
  EXPECT_NE(f[Region::kEyeLeft].reason.find("too small (11.2 px < 15 px)"), std::string::npos)
      << f[Region::kEyeLeft].reason;
  EXPECT_TRUE(f[Region::kMouth].ok);  // 49 units * 0.3 = 14.7 px >= 13
}

TEST(Eyelids, ClosureFromLidPoints) {
  Shape68 open = Face(200, 200, 1.0, 0.2);
  EXPECT_NEAR(EyeOpening(open, Region::kEyeRight), 10.0 / 35.0, 1e-9);
  EXPECT_NEAR(EyeOpening(open, Region::kEyeLeft), 10.0 / 35.0, 1e-9);
  const double reference = EyeOpening(open, Region::kEyeLeft);
  Shape68 half = open;
  // Each left lid point a quarter of the way to the one facing it.
  using namespace landmark;
  for (auto [upper, lower] : {std::pair{kLeftUpperLidFirst, kLeftLowerLidLast},
                              std::pair{kLeftUpperLidLast, kLeftLowerLidFirst}}) {
    half[upper] = 0.75 * open[upper] + 0.25 * open[lower];
    half[lower] = 0.75 * open[lower] + 0.25 * open[upper];
  }
  EXPECT_NEAR(LandmarkClosure(EyeOpening(half, Region::kEyeLeft), reference), 0.5, 1e-9);
  EXPECT_EQ(LandmarkClosure(2 * reference, reference), 0.0);
  EXPECT_EQ(LandmarkClosure(0.0, reference), 1.0);
  EXPECT_EQ(OpenEyeReference({open, open, half}).left, reference);
}

}  // namespace
}  // namespace avp::appearance

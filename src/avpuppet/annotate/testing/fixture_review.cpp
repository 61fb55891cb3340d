#include "avpuppet/annotate/testing/fixture_review.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "avpuppet/articulatory/testing/synthetic_face.h"
#include "avpuppet/video/image_io.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::annotate::testing {
namespace {

namespace fs = std::filesystem;

std::vector<cv::Point> Polygon(const Shape68& s, int first, int last) {
  std::vector<cv::Point> points;
  for (int k = first; k <= last; ++k) points.emplace_back(int(s[k].x), int(s[k].y));
  return points;
}

// The face drawn under its landmarks, so a person (or a screenshot) can see what they mark.
cv::Mat DrawFace(const Shape68& s) {
  using namespace landmark;
  cv::Mat image(220, 200, CV_8UC3, cv::Scalar(70, 60, 50));
  std::vector<cv::Point> outline = Polygon(s, kJawFirst, kJawLast);
  for (int k = kLeftBrowLast; k >= kRightBrowFirst; --k)
    outline.emplace_back(int(s[k].x), int(s[k].y - 12));
  cv::fillPoly(image, std::vector<std::vector<cv::Point>>{outline}, cv::Scalar(120, 150, 200));
  cv::fillPoly(image,
               std::vector<std::vector<cv::Point>>{Polygon(s, kOuterLipFirst, kOuterLipLast)},
               cv::Scalar(90, 80, 170));
  cv::fillPoly(image,
               std::vector<std::vector<cv::Point>>{Polygon(s, kInnerLipFirst, kInnerLipLast)},
               cv::Scalar(30, 25, 45));
  for (const auto& [first, last] :
       {std::pair{kRightEyeFirst, kRightEyeLast}, std::pair{kLeftEyeFirst, kLeftEyeLast}})
    cv::fillPoly(image, std::vector<std::vector<cv::Point>>{Polygon(s, first, last)},
                 cv::Scalar(235, 235, 235));
  for (const auto& [first, last] :
       {std::pair{kRightBrowFirst, kRightBrowLast}, std::pair{kLeftBrowFirst, kLeftBrowLast}})
    cv::polylines(image, Polygon(s, first, last), false, cv::Scalar(40, 50, 70), 3);
  cv::polylines(image, Polygon(s, kNoseRidgeFirst, kNoseRidgeLast), false, cv::Scalar(95, 120, 170),
                2);
  return image;
}

}  // namespace

personal::LandmarkReview WriteFixtureReview(const fs::path& dir) {
  fs::create_directories(dir / "frames");
  personal::LandmarkReview review;
  review.inputs = {"fixture.mp4"};
  const char* reasons[] = {"low confidence", "model residual", "coverage"};
  for (int i = 0; i < 3; ++i) {
    articulatory::testing::TrueArticulation a;
    a.jaw_drop = i == 1 ? 12.0 : 0.0;
    const Shape68 head = articulatory::testing::Articulate(a);
    Shape68 shape;  // the head frame (eye corners 100 apart) scaled into a 200 x 220 crop
    for (int k = 0; k < kLandmarkCount; ++k)
      shape[k] = {100 + 0.8 * head[k].x, 90 + 0.8 * head[k].y};
    personal::ReviewItem item;
    item.id = "frame-00" + std::to_string(i + 1);
    item.input = "fixture.mp4";
    item.frame = 10 + 20 * i;
    item.timestamp_s = item.frame / 25.0;
    item.image = "frames/" + item.id + ".png";
    item.origin = {140, 60};
    item.reason = reasons[i];
    item.confidence = i == 0 ? 0.31 : 0.8;
    item.residual_z = i == 1 ? 6.2 : 0.4;
    item.tracked = shape;
    video::SaveImage(dir / item.image, video::ToImage(DrawFace(shape)));
    review.items.push_back(item);
  }
  personal::WriteLandmarkReview(dir, &review);
  return review;
}

}  // namespace avp::annotate::testing

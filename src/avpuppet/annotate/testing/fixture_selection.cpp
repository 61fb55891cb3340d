#include "avpuppet/annotate/testing/fixture_selection.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>

#include "avpuppet/video/image_io.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::annotate::testing {
namespace {

namespace fs = std::filesystem;
using appearance::Region;

// An eye, its upper lid lowered by `closure` (0 open .. 1 closed), as a crop might show it.
cv::Mat DrawEye(double closure) {
  cv::Mat image(72, 120, CV_8UC3, cv::Scalar(120, 150, 200));
  const cv::Point centre(60, 38);
  cv::ellipse(image, centre, {34, 16}, 0, 0, 360, cv::Scalar(235, 235, 235), cv::FILLED);
  cv::circle(image, centre, 11, cv::Scalar(60, 90, 40), cv::FILLED);
  cv::circle(image, centre, 5, cv::Scalar(20, 20, 20), cv::FILLED);
  const int lid_bottom = 22 + static_cast<int>(32 * closure);
  cv::rectangle(image, {20, 0}, {100, lid_bottom}, cv::Scalar(105, 135, 190), cv::FILLED);
  return image;
}

// An open mouth with the tongue's tip at (tip_x, tip_y).
cv::Mat DrawMouth(int tip_x, int tip_y) {
  cv::Mat image(92, 140, CV_8UC3, cv::Scalar(120, 150, 200));
  const cv::Point centre(70, 46);
  cv::ellipse(image, centre, {46, 24}, 0, 0, 360, cv::Scalar(90, 80, 170), cv::FILLED);
  cv::ellipse(image, centre, {36, 14}, 0, 0, 360, cv::Scalar(30, 25, 45), cv::FILLED);
  cv::ellipse(image, {tip_x, tip_y}, {20, 8}, 0, 0, 360, cv::Scalar(120, 110, 210), cv::FILLED);
  return image;
}

appearance::SelectionItem Item(const appearance::FeatureOptions& features, Region region, int index,
                               int frame) {
  appearance::SelectionItem item;
  item.id = std::string(appearance::RegionName(region)) + "-00" + std::to_string(index);
  item.region = region;
  item.input = "fixture.mp4";
  item.frame = frame;
  item.timestamp_s = frame / 25.0;
  item.crop = "crops/" + item.id + ".png";
  item.coefficients.assign(static_cast<std::size_t>(features.For(region).Coefficients()), 0.5f);
  return item;
}

void WriteCrop(const fs::path& dir, const appearance::SelectionItem& item, const cv::Mat& image) {
  video::SaveImage(dir / item.crop, video::ToImage(image));
}

}  // namespace

appearance::Selection WriteFixtureSelection(const fs::path& dir) {
  fs::create_directories(dir / "crops");
  appearance::Selection selection;
  selection.inputs = {"fixture.mp4"};
  selection.frames_considered = 100;
  selection.items = {Item(selection.features, Region::kEyeLeft, 0, 10),
                     Item(selection.features, Region::kEyeRight, 1, 42),
                     Item(selection.features, Region::kMouth, 2, 57),
                     Item(selection.features, Region::kMouth, 3, 83)};
  selection.items[0].landmark_eyelid = 0.15;
  selection.items[1].landmark_eyelid = 0.6;
  WriteCrop(dir, selection.items[0], DrawEye(0.15));
  WriteCrop(dir, selection.items[1], DrawEye(0.6));
  WriteCrop(dir, selection.items[2], DrawMouth(78, 44));
  WriteCrop(dir, selection.items[3], DrawMouth(60, 52));
  appearance::WriteSelection(dir, &selection);

  // As select-frames leaves it: eyelids pre-filled from the landmarks, the tongue empty.
  appearance::Annotations annotations;
  annotations.selection_digest = selection.digest;
  for (const appearance::SelectionItem& item : selection.items)
    if (item.landmark_eyelid)
      annotations.labels[item.id] = {item.landmark_eyelid, std::nullopt, "landmarks"};
  appearance::WriteAnnotations(dir, selection, annotations);
  return selection;
}

}  // namespace avp::annotate::testing

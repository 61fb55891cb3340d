#include "avpuppet/eval/detector_calibration.h"

#include <algorithm>

#include "avpuppet/core/statistics.h"
#include "avpuppet/io/pts.h"
#include "avpuppet/video/image_io.h"

namespace avp::eval {
namespace {

struct Pairs {
  std::vector<Box> raw, target;
};

BackendCalibration Fit(const Pairs& p) {
  BackendCalibration c;
  c.matched = static_cast<int>(p.raw.size());
  if (p.raw.empty()) return c;
  std::vector<double> dx, dy, sx, sy;
  for (std::size_t i = 0; i < p.raw.size(); ++i) {
    const Box& r = p.raw[i];
    const Box& t = p.target[i];
    dx.push_back((t.Center().x - r.Center().x) / r.width);
    dy.push_back((t.Center().y - r.Center().y) / r.height);
    sx.push_back(t.width / r.width);
    sy.push_back(t.height / r.height);
  }
  c.adjustment = {Median(dx), Median(dy), Median(sx), Median(sy)};
  for (std::size_t i = 0; i < p.raw.size(); ++i) {
    c.mean_iou_raw += IntersectionOverUnion(p.raw[i], p.target[i]);
    c.mean_iou_adjusted += IntersectionOverUnion(AdjustBox(p.raw[i], c.adjustment), p.target[i]);
  }
  c.mean_iou_raw /= c.matched;
  c.mean_iou_adjusted /= c.matched;
  return c;
}

}  // namespace

DetectorCalibration CalibrateDetector(const std::vector<LabelledImage>& images,
                                      const tracking::TrackingOptions& options,
                                      const std::function<void(int done, int total)>& progress) {
  detection::DetectorOptions hog_options = options.detector, haar_options = options.detector;
  hog_options.backend = detection::DetectorBackend::kHog;
  haar_options.backend = detection::DetectorBackend::kHaar;
  haar_options.haar.to_landmark_box = {};  // raw cascade boxes
  auto hog = detection::FaceDetector::Create(hog_options);
  auto haar = detection::FaceDetector::Create(haar_options);
  auto model = landmarks::LandmarkTracker::Create(options.landmarks);

  Pairs hog_pairs, haar_pairs;
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (progress) progress(int(i) + 1, int(images.size()));
    const Image image = video::LoadImage(images[i].image);
    const Shape68 truth = io::ReadPts(images[i].pts);
    const Box target = model->BoxFromShape(truth);
    for (auto [detector, pairs] : {std::pair{hog.get(), &hog_pairs}, {haar.get(), &haar_pairs}}) {
      for (const detection::Detection& d : detector->Detect(image)) {
        if (IntersectionOverUnion(d.box, target) < 0.3 && !BoxMatchesShape(d.box, truth)) continue;
        pairs->raw.push_back(d.box);
        pairs->target.push_back(target);
        break;
      }
    }
  }
  DetectorCalibration out;
  out.images = static_cast<int>(images.size());
  out.hog = Fit(hog_pairs);
  out.haar = Fit(haar_pairs);
  return out;
}

}  // namespace avp::eval

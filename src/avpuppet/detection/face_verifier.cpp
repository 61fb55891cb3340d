#include "avpuppet/detection/face_verifier.h"

#include <dlib/image_processing/frontal_face_detector.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "avpuppet/core/geometry.h"
#include "avpuppet/detection/dlib_interop.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::detection {

namespace {
// dlib's frontal detector windows are 80x80 px at pyramid level 0. The box to verify comes
// from landmarks in the detector's own convention, so one level at about that size suffices;
// a second level doubled the cost (1.2 vs 0.6 ms per call on a GRID frame) for no gain.
constexpr double kWindowSide = 80.0;
constexpr double kTargetFaceSide = 82.0;
}  // namespace

class HogFaceVerifier final : public FaceVerifier {
 public:
  explicit HogFaceVerifier(const VerifierOptions& options);
  double Score(const Image& image, const Box& box) override;

 private:
  VerifierOptions options_;
  dlib::frontal_face_detector detector_;
  cv::Mat crop_;
  cv::Mat grey_;
};

std::string VerifierOptions::Check() const {
  if (!(context >= 0.0 && context <= 2.0)) return "verifier context must be in [0, 2]";
  if (!(min_overlap > 0.0 && min_overlap < 1.0)) return "verifier overlap must be in (0, 1)";
  return {};
}

std::unique_ptr<FaceVerifier> FaceVerifier::Create(const VerifierOptions& options) {
  if (std::string error = options.Check(); !error.empty())
    throw std::invalid_argument("verifier options: " + error);
  return std::make_unique<HogFaceVerifier>(options);
}

HogFaceVerifier::HogFaceVerifier(const VerifierOptions& options) : options_(options) {
  const dlib::frontal_face_detector& full = SharedFrontalFaceDetector();
  dlib::frontal_face_detector::image_scanner_type scanner;
  scanner.copy_configuration(full.get_scanner());
  scanner.set_max_pyramid_levels(1);
  std::vector<dlib::frontal_face_detector::feature_vector_type> weights;
  for (unsigned long i = 0; i < full.num_detectors(); ++i) weights.push_back(full.get_w(i));
  detector_ = dlib::frontal_face_detector(scanner, full.get_overlap_tester(), weights);
}

double HogFaceVerifier::Score(const Image& image, const Box& box) {
  const VerifierOptions& o = options_;
  if (box.Empty() || image.empty()) return o.floor_score;
  const double side = std::max(box.width, box.height);
  const double scale = kTargetFaceSide / side;
  const double margin = o.context * side;
  // Region around the box, in image pixels, clipped to the image.
  const int x0 = std::max(0, static_cast<int>(std::floor(box.left - margin)));
  const int y0 = std::max(0, static_cast<int>(std::floor(box.top - margin)));
  const int x1 = std::min(image.width(), static_cast<int>(std::ceil(box.Right() + margin)));
  const int y1 = std::min(image.height(), static_cast<int>(std::ceil(box.Bottom() + margin)));
  if (x1 - x0 < 8 || y1 - y0 < 8) return o.floor_score;

  const cv::Mat region = video::AsMat(image)(cv::Rect(x0, y0, x1 - x0, y1 - y0));
  const cv::Size size(std::max(1, static_cast<int>(std::lround((x1 - x0) * scale))),
                      std::max(1, static_cast<int>(std::lround((y1 - y0) * scale))));
  if (size.width < kWindowSide || size.height < kWindowSide) return o.floor_score;
  cv::resize(region, crop_, size, 0, 0, scale < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  if (crop_.channels() == 3) {
    cv::cvtColor(crop_, grey_, cv::COLOR_BGR2GRAY);
  } else {
    grey_ = crop_;
  }

  std::vector<dlib::rect_detection> found;
  dlib::cv_image<unsigned char> view(grey_);
  detector_(view, found, o.floor_score);

  const Box expected{(box.left - x0) * scale, (box.top - y0) * scale, box.width * scale,
                     box.height * scale};
  double best = o.floor_score;
  for (const dlib::rect_detection& d : found) {
    if (IntersectionOverUnion(FromDlib(d.rect), expected) >= o.min_overlap)
      best = std::max(best, d.detection_confidence);
  }
  return best;
}

double ScoreToConfidence(double score) { return 1.0 / (1.0 + std::exp(-2.0 * score)); }

}  // namespace avp::detection

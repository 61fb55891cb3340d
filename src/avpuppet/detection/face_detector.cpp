#include "avpuppet/detection/face_detector.h"

#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/revision.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "avpuppet/core/cache_dir.h"
#include "avpuppet/core/json_fields.h"
#include "avpuppet/detection/dlib_interop.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::detection {
namespace {

void SortBestFirst(std::vector<Detection>* detections) {
  std::stable_sort(detections->begin(), detections->end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
}

}  // namespace

namespace {

std::optional<std::filesystem::path> DetectorCachePath() {
  const std::optional<std::filesystem::path> dir = UserCacheDir();
  if (!dir) return std::nullopt;
  return *dir /
         ("dlib-" + std::to_string(DLIB_MAJOR_VERSION) + "." + std::to_string(DLIB_MINOR_VERSION) +
          "." + std::to_string(DLIB_PATCH_VERSION) + "-frontal_face_detector.dat");
}

// The file is the serialised detector followed by its digest (json_fields::Digest, 16 hex
// digits): a damaged cache file is decoded again, not trusted.
constexpr std::size_t kDigestSize = 16;

std::optional<dlib::frontal_face_detector> ReadCachedDetector(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() <= kDigestSize) return std::nullopt;
  const std::string stored = bytes.substr(bytes.size() - kDigestSize);
  bytes.resize(bytes.size() - kDigestSize);
  if (stored != json_fields::Digest(bytes)) return std::nullopt;
  try {
    std::istringstream stream(bytes);
    dlib::frontal_face_detector detector;
    dlib::deserialize(detector, stream);
    return detector;
  } catch (const dlib::serialization_error&) {
    return std::nullopt;
  }
}

void WriteCachedDetector(const std::filesystem::path& path,
                         const dlib::frontal_face_detector& detector) {
  std::ostringstream stream;
  dlib::serialize(detector, stream);
  std::string bytes = stream.str();
  bytes += json_fields::Digest(bytes);
  WriteCacheFile(path, bytes);
}

}  // namespace

dlib::frontal_face_detector LoadFrontalFaceDetector() {
  const std::optional<std::filesystem::path> cache = DetectorCachePath();
  if (cache)
    if (std::optional<dlib::frontal_face_detector> cached = ReadCachedDetector(*cache))
      return *std::move(cached);
  dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
  if (cache) WriteCachedDetector(*cache, detector);
  return detector;
}

const dlib::frontal_face_detector& SharedFrontalFaceDetector() {
  static const dlib::frontal_face_detector detector = LoadFrontalFaceDetector();
  return detector;
}

bool IsNearlyUniform(const Image& image, double max_stddev) {
  if (image.empty()) return true;
  constexpr int kSamplesPerSide = 48;
  const int step_x = std::max(1, image.width() / kSamplesPerSide);
  const int step_y = std::max(1, image.height() / kSamplesPerSide);
  double sum = 0.0, sum_sq = 0.0;
  long n = 0;
  for (int y = step_y / 2; y < image.height(); y += step_y) {
    const std::uint8_t* row = image.row(y);
    for (int x = step_x / 2; x < image.width(); x += step_x) {
      const std::uint8_t* p = row + static_cast<std::ptrdiff_t>(x) * image.channels();
      const double v = image.channels() == 1 ? p[0] : (p[0] + p[1] + p[2]) / 3.0;
      sum += v;
      sum_sq += v * v;
      ++n;
    }
  }
  const double mean = sum / static_cast<double>(n);
  const double variance = std::max(0.0, sum_sq / static_cast<double>(n) - mean * mean);
  return variance <= max_stddev * max_stddev;
}

namespace {

class HogDetector final : public FaceDetector {
 public:
  explicit HogDetector(const HogOptions& options)
      : options_(options), detector_(SharedFrontalFaceDetector()) {}

  std::vector<Detection> Detect(const Image& image) override {
    if (IsNearlyUniform(image)) return {};
    std::vector<dlib::rect_detection> found;
    if (options_.upsample == 0) {
      WithDlibImage(image,
                    [&](const auto& view) { detector_(view, found, options_.adjust_threshold); });
    } else {
      // The pyramid_up'ed image must be owned; dlib detects on it and boxes are scaled back.
      dlib::array2d<unsigned char> grey;
      WithDlibImage(image, [&](const auto& view) { dlib::assign_image(grey, view); });
      for (int i = 0; i < options_.upsample; ++i) dlib::pyramid_up(grey);
      detector_(grey, found, options_.adjust_threshold);
    }
    const double scale = std::ldexp(1.0, -options_.upsample);
    std::vector<Detection> out;
    out.reserve(found.size());
    for (const dlib::rect_detection& d : found) {
      Box b = FromDlib(d.rect);
      b = {b.left * scale, b.top * scale, b.width * scale, b.height * scale};
      out.push_back({b, d.detection_confidence, DetectorBackend::kHog});
    }
    SortBestFirst(&out);
    return out;
  }

 private:
  HogOptions options_;
  dlib::frontal_face_detector detector_;
};

class HaarDetector final : public FaceDetector {
 public:
  explicit HaarDetector(const HaarOptions& options) : options_(options) {
    if (!std::filesystem::exists(options.cascade))
      throw std::runtime_error("Haar cascade not found: " + options.cascade.string() +
                               " (install opencv-data)");
    if (!cascade_.load(options.cascade.string()))
      throw std::runtime_error("cannot load Haar cascade: " + options.cascade.string());
  }

  std::vector<Detection> Detect(const Image& image) override {
    if (IsNearlyUniform(image)) return {};
    cv::Mat mat = video::AsMat(image);
    if (image.channels() == 3) {
      cv::cvtColor(mat, grey_, cv::COLOR_BGR2GRAY);
    } else {
      mat.copyTo(grey_);
    }
    cv::equalizeHist(grey_, grey_);
    const int min_side = std::max(
        20, static_cast<int>(options_.min_size_fraction * std::min(grey_.cols, grey_.rows)));
    std::vector<cv::Rect> rects;
    std::vector<int> neighbours;
    cascade_.detectMultiScale(grey_, rects, neighbours, options_.scale_factor,
                              options_.min_neighbors, 0, cv::Size(min_side, min_side));
    std::vector<Detection> out;
    out.reserve(rects.size());
    for (std::size_t i = 0; i < rects.size(); ++i) {
      out.push_back({AdjustBox(video::FromCv(rects[i]), options_.to_landmark_box),
                     static_cast<double>(neighbours[i]), DetectorBackend::kHaar});
    }
    SortBestFirst(&out);
    return out;
  }

 private:
  HaarOptions options_;
  cv::CascadeClassifier cascade_;
  cv::Mat grey_;
};

class HogThenHaarDetector final : public FaceDetector {
 public:
  explicit HogThenHaarDetector(const DetectorOptions& options)
      : hog_(options.hog), haar_(options.haar) {}

  std::vector<Detection> Detect(const Image& image) override {
    std::vector<Detection> found = hog_.Detect(image);
    if (!found.empty()) return found;
    return haar_.Detect(image);
  }

 private:
  HogDetector hog_;
  HaarDetector haar_;
};

}  // namespace

DetectorBackend ParseDetectorBackend(const std::string& name) {
  if (name == "hog") return DetectorBackend::kHog;
  if (name == "haar") return DetectorBackend::kHaar;
  if (name == "hog+haar") return DetectorBackend::kHogThenHaar;
  throw std::invalid_argument("unknown detector '" + name + "' (expected hog, haar or hog+haar)");
}

std::string ToString(DetectorBackend backend) {
  switch (backend) {
    case DetectorBackend::kHog:
      return "hog";
    case DetectorBackend::kHaar:
      return "haar";
    case DetectorBackend::kHogThenHaar:
      return "hog+haar";
  }
  return "?";
}

std::string DetectorOptions::Check() const {
  if (hog.upsample < 0 || hog.upsample > 3) return "HOG upsample must be in 0..3";
  if (!(haar.scale_factor > 1.0)) return "Haar scale factor must be > 1";
  if (haar.min_neighbors < 0) return "Haar min neighbours must be >= 0";
  if (!(haar.min_size_fraction > 0.0 && haar.min_size_fraction < 1.0))
    return "Haar minimum face size must be a fraction in (0, 1)";
  return {};
}

std::unique_ptr<FaceDetector> FaceDetector::Create(const DetectorOptions& options) {
  if (std::string error = options.Check(); !error.empty())
    throw std::invalid_argument("detector options: " + error);
  switch (options.backend) {
    case DetectorBackend::kHog:
      return std::make_unique<HogDetector>(options.hog);
    case DetectorBackend::kHaar:
      return std::make_unique<HaarDetector>(options.haar);
    case DetectorBackend::kHogThenHaar:
      return std::make_unique<HogThenHaarDetector>(options);
  }
  throw std::invalid_argument("unknown detector backend");
}

FaceChoice FaceChoice::Parse(const std::string& text) {
  FaceChoice c;
  if (text == "largest") return c;
  if (text == "leftmost") {
    c.rule = Rule::kLeftmost;
    return c;
  }
  if (text == "rightmost") {
    c.rule = Rule::kRightmost;
    return c;
  }
  const std::size_t comma = text.find(',');
  if (comma != std::string::npos) {
    try {
      std::size_t used_x = 0, used_y = 0;
      const std::string xs = text.substr(0, comma), ys = text.substr(comma + 1);
      c.point = {std::stod(xs, &used_x), std::stod(ys, &used_y)};
      if (used_x == xs.size() && used_y == ys.size()) {
        c.rule = Rule::kNearestPoint;
        return c;
      }
    } catch (const std::exception&) {
    }
  }
  throw std::invalid_argument("unknown face choice '" + text +
                              "' (expected largest, leftmost, rightmost or X,Y)");
}

int NearestFace(const std::vector<Detection>& detections, Point2 point) {
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const double d = Distance(detections[i].box.Center(), point);
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

int ChooseFace(const std::vector<Detection>& detections, const FaceChoice& choice) {
  if (detections.empty()) return -1;
  if (choice.rule == FaceChoice::Rule::kNearestPoint) return NearestFace(detections, choice.point);
  int best = 0;
  for (std::size_t i = 1; i < detections.size(); ++i) {
    const Box& b = detections[i].box;
    const Box& cur = detections[static_cast<std::size_t>(best)].box;
    bool better = false;
    switch (choice.rule) {
      case FaceChoice::Rule::kLargest:
        better = b.Area() > cur.Area();
        break;
      case FaceChoice::Rule::kLeftmost:
        better = b.Center().x < cur.Center().x;
        break;
      case FaceChoice::Rule::kRightmost:
        better = b.Center().x > cur.Center().x;
        break;
      case FaceChoice::Rule::kNearestPoint:
        break;
    }
    if (better) best = static_cast<int>(i);
  }
  return best;
}

}  // namespace avp::detection

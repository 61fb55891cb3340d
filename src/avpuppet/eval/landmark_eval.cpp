#include "avpuppet/eval/landmark_eval.h"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/opencv/cv_image.h>

#include <algorithm>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>

#include "avpuppet/core/geometry.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/detection/dlib_interop.h"
#include "avpuppet/io/pts.h"
#include "avpuppet/tracking/face_tracker.h"
#include "avpuppet/video/image_io.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::eval {

namespace fs = std::filesystem;

std::vector<LabelledImage> FindLabelledImages(const std::vector<fs::path>& dirs) {
  std::vector<LabelledImage> out;
  for (const fs::path& dir : dirs) {
    if (!fs::is_directory(dir)) throw std::runtime_error("not a folder: " + dir.string());
    std::size_t before = out.size();
    for (const auto& entry : fs::directory_iterator(dir)) {
      const fs::path& p = entry.path();
      if (!entry.is_regular_file() || !video::IsImageFile(p)) continue;
      fs::path pts = p;
      pts.replace_extension(".pts");
      if (fs::exists(pts)) out.push_back({p, pts});
    }
    if (out.size() == before)
      throw std::runtime_error("no images with .pts annotations in " + dir.string());
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(before), out.end(),
              [](const LabelledImage& a, const LabelledImage& b) { return a.image < b.image; });
  }
  return out;
}

ErrorSummary Summarise(std::vector<double> errors, double failure_threshold) {
  ErrorSummary s;
  s.count = static_cast<int>(errors.size());
  if (errors.empty()) return s;
  double sum = 0.0;
  int failures = 0;
  for (double e : errors) {
    sum += e;
    failures += e > failure_threshold;
  }
  s.mean = sum / s.count;
  s.median = Median(errors);
  s.failure_rate = double(failures) / s.count;
  return s;
}

namespace {

// The detection on the annotated face, best-scored first; -1 if none.
int MatchingDetection(const std::vector<detection::Detection>& dets, const Shape68& truth) {
  for (std::size_t i = 0; i < dets.size(); ++i)
    if (BoxMatchesShape(dets[i].box, truth)) return static_cast<int>(i);
  return -1;
}

}  // namespace

LandmarkEvalReport EvaluateLandmarks(const std::vector<LabelledImage>& images,
                                     const LandmarkEvalOptions& options) {
  std::vector<Shape68> truths;
  truths.reserve(images.size());
  for (const LabelledImage& image : images) truths.push_back(io::ReadPts(image.pts));
  auto detector = detection::FaceDetector::Create(options.tracking.detector);
  auto model = landmarks::LandmarkTracker::Create(options.tracking.landmarks);
  dlib::frontal_face_detector dlib_detector = dlib::get_frontal_face_detector();
  dlib::shape_predictor dlib_predictor;
  // The baseline is dlib's documented use with dlib's own model, whatever backend is measured.
  dlib::deserialize(landmarks::DlibBaselineModel(options.tracking.landmarks).string()) >>
      dlib_predictor;
  const int refine = options.tracking.tracker.refine_iterations;

  LandmarkEvalReport report;
  report.images = static_cast<int>(images.size());
  report.failure_threshold = options.failure_threshold;
  std::vector<double> ours, ours_same, dlib_same;
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (options.progress) options.progress(int(i) + 1, int(images.size()));
    const Image image = video::LoadImage(images[i].image);
    const Shape68& truth = truths[i];
    FaceResult face;
    face.image = images[i].image;

    const std::vector<detection::Detection> dets = detector->Detect(image);
    const int k = MatchingDetection(dets, truth);
    if (k >= 0) {
      const detection::Detection& d = dets[static_cast<std::size_t>(k)];
      face.detected_by = d.backend;
      face.nme = NormalisedMeanError(
          tracking::FitFromDetection(*model, image, d.box, refine).landmarks, truth);
      ours.push_back(face.nme);
      ++report.detected;
    }

    // dlib's documented use: HOG detector, predictor on its rectangle, integer points.
    cv::Mat mat = video::AsMat(image);
    dlib::cv_image<dlib::bgr_pixel> view(mat);
    std::vector<detection::Detection> hog;
    for (const dlib::rectangle& r : dlib_detector(view))
      hog.push_back({detection::FromDlib(r), 0.0, detection::DetectorBackend::kHog});
    const int h = MatchingDetection(hog, truth);
    if (h >= 0) {
      ++report.dlib_detected;
      const Shape68 dlib_shape = detection::FromDlib(
          dlib_predictor(view, detection::ToDlib(hog[static_cast<std::size_t>(h)].box)));
      face.dlib_nme = NormalisedMeanError(dlib_shape, truth);
      dlib_same.push_back(*face.dlib_nme);
      if (face.detected_by) ours_same.push_back(face.nme);
      face.ours_on_hog_box_nme = NormalisedMeanError(
          tracking::FitFromDetection(*model, image, hog[static_cast<std::size_t>(h)].box, refine)
              .landmarks,
          truth);
    }
    report.faces.push_back(face);
  }
  report.ours = Summarise(ours, options.failure_threshold);
  report.ours_same_faces = Summarise(ours_same, options.failure_threshold);
  report.dlib_same_faces = Summarise(dlib_same, options.failure_threshold);
  return report;
}

std::string CumulativeErrorSvg(const std::vector<Curve>& curves, double max_error) {
  const double w = 640, h = 440, left = 60, right = 20, top = 20, bottom = 50;
  const double pw = w - left - right, ph = h - top - bottom;
  auto X = [&](double e) { return left + pw * std::min(e, max_error) / max_error; };
  auto Y = [&](double f) { return top + ph * (1.0 - f); };
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd"};
  std::ostringstream svg;
  svg.setf(std::ios::fixed);
  svg.precision(2);
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
      << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (int t = 0; t <= 10; ++t) {
    const double f = t / 10.0, e = max_error * t / 10.0;
    svg << "<line x1=\"" << left << "\" y1=\"" << Y(f) << "\" x2=\"" << left + pw << "\" y2=\""
        << Y(f) << "\" stroke=\"#ddd\"/>\n"
        << "<text x=\"" << left - 8 << "\" y=\"" << Y(f) + 4 << "\" text-anchor=\"end\">" << f
        << "</text>\n"
        << "<line x1=\"" << X(e) << "\" y1=\"" << top << "\" x2=\"" << X(e) << "\" y2=\""
        << top + ph << "\" stroke=\"#ddd\"/>\n"
        << "<text x=\"" << X(e) << "\" y=\"" << top + ph + 16 << "\" text-anchor=\"middle\">"
        << std::setprecision(3) << e << std::setprecision(2) << "</text>\n";
  }
  svg << "<text x=\"" << left + pw / 2 << "\" y=\"" << h - 10
      << "\" text-anchor=\"middle\">normalised mean error (inter-ocular)</text>\n"
      << "<text x=\"16\" y=\"" << top + ph / 2 << "\" transform=\"rotate(-90 16 " << top + ph / 2
      << ")\" text-anchor=\"middle\">share of faces</text>\n";
  for (std::size_t c = 0; c < curves.size(); ++c) {
    std::vector<double> e = curves[c].errors;
    std::sort(e.begin(), e.end());
    const double n = std::max(1, curves[c].total);
    svg << "<polyline fill=\"none\" stroke-width=\"2\" stroke=\"" << kColours[c % 5]
        << "\" points=\"" << X(0) << "," << Y(0);
    for (std::size_t i = 0; i < e.size() && e[i] <= max_error; ++i)
      svg << " " << X(e[i]) << "," << Y(i / n) << " " << X(e[i]) << "," << Y((i + 1) / n);
    const auto below = std::upper_bound(e.begin(), e.end(), max_error) - e.begin();
    svg << " " << X(max_error) << "," << Y(below / n) << "\"/>\n";
    svg << "<text x=\"" << left + pw - 10 << "\" y=\"" << Y(0) - 16.0 * (curves.size() - c)
        << "\" text-anchor=\"end\" fill=\"" << kColours[c % 5] << "\">" << curves[c].label
        << "</text>\n";
  }
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace avp::eval

// avpuppet eval-landmarks and calibrate-detector: accuracy and box conventions on annotated
// images (folders of images with iBUG .pts files).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/eval/detector_calibration.h"
#include "avpuppet/eval/landmark_eval.h"

namespace avp::cli {
namespace {

namespace fs = std::filesystem;

void PrintSummary(const char* label, const eval::ErrorSummary& s, double threshold) {
  std::printf("  %-34s faces %4d  mean %.4f  median %.4f  failure@%.2f %.3f\n", label, s.count,
              s.mean, s.median, threshold, s.failure_rate);
}

struct EvalFlags {
  std::vector<std::string> dirs;
  std::string ced;
  std::string per_face_csv;
  double threshold = 0.08;
  double ced_max = 0.1;
  bool quiet = false;
  TrackingFlags tracking;
};

int RunEvalLandmarks(const EvalFlags& f) {
  std::vector<fs::path> dirs(f.dirs.begin(), f.dirs.end());
  const auto images = eval::FindLabelledImages(dirs);
  eval::LandmarkEvalOptions o;
  o.tracking = f.tracking.ToOptions();
  o.failure_threshold = f.threshold;
  Progress progress("eval-landmarks", f.quiet);
  o.progress = [&](int done, int total) { progress.Update(done, total); };
  const eval::LandmarkEvalReport r = eval::EvaluateLandmarks(images, o);
  progress.Finish();

  std::printf("eval-landmarks: %d annotated images\n", r.images);
  std::printf("  detection rate: avpuppet (%s) %.3f (%d), dlib HOG %.3f (%d)\n",
              f.tracking.detector.c_str(), r.DetectionRate(), r.detected, r.DlibDetectionRate(),
              r.dlib_detected);
  std::printf("  normalised mean error (mean point distance / outer eye corners 36-45):\n");
  PrintSummary("avpuppet, all detected faces", r.ours, r.failure_threshold);
  PrintSummary("avpuppet, faces dlib HOG finds", r.ours_same_faces, r.failure_threshold);
  PrintSummary("dlib documented use, same faces", r.dlib_same_faces, r.failure_threshold);

  if (!f.ced.empty()) {
    std::vector<double> ours, dlib;
    for (const eval::FaceResult& face : r.faces) {
      if (face.detected_by) ours.push_back(face.nme);
      if (face.dlib_nme) dlib.push_back(*face.dlib_nme);
    }
    WriteFileAtomically(
        f.ced, eval::CumulativeErrorSvg({{"avpuppet (" + f.tracking.detector + ")", ours, r.images},
                                         {"dlib HOG + shape_predictor", dlib, r.images}},
                                        f.ced_max));
    std::printf("  wrote cumulative error curve %s\n", f.ced.c_str());
  }
  if (!f.per_face_csv.empty()) {
    std::string text = "image,detected_by,nme,dlib_nme\n";
    char buf[64];
    for (const eval::FaceResult& face : r.faces) {
      text += face.image.string() + ",";
      text += face.detected_by ? detection::ToString(*face.detected_by) : "";
      std::snprintf(buf, sizeof buf, ",%.6f,", face.detected_by ? face.nme : 0.0);
      text += face.detected_by ? buf : ",,";
      if (face.dlib_nme) {
        std::snprintf(buf, sizeof buf, "%.6f", *face.dlib_nme);
        text += buf;
      }
      text += "\n";
    }
    WriteFileAtomically(f.per_face_csv, text);
  }
  return 0;
}

struct CalibrateFlags {
  std::vector<std::string> dirs;
  bool quiet = false;
  TrackingFlags tracking;
};

int RunCalibrate(const CalibrateFlags& f) {
  std::vector<fs::path> dirs(f.dirs.begin(), f.dirs.end());
  const auto images = eval::FindLabelledImages(dirs);
  Progress progress("calibrate-detector", f.quiet);
  const eval::DetectorCalibration c = eval::CalibrateDetector(
      images, f.tracking.ToOptions(), [&](int done, int total) { progress.Update(done, total); });
  progress.Finish();
  std::printf("calibrate-detector: %d annotated images; box -> landmark-model box (medians)\n",
              c.images);
  for (auto [name, b] : {std::pair{"hog", &c.hog}, {"haar", &c.haar}}) {
    std::printf(
        "  %-4s faces %4d  dx %+.4f dy %+.4f scale_x %.4f scale_y %.4f  IoU raw %.3f -> "
        "adjusted %.3f\n",
        name, b->matched, b->adjustment.dx, b->adjustment.dy, b->adjustment.scale_x,
        b->adjustment.scale_y, b->mean_iou_raw, b->mean_iou_adjusted);
  }
  return 0;
}

}  // namespace

Command RegisterEvalLandmarks(CLI::App& app) {
  auto f = std::make_shared<EvalFlags>();
  CLI::App* c = app.add_subcommand(
      "eval-landmarks",
      "Landmark accuracy on folders of images with iBUG .pts (300-W protocol), against dlib");
  c->add_option("dirs", f->dirs, "Folders of images with .pts annotations")->required();
  c->add_option("--ced", f->ced, "Write the cumulative error curve as SVG");
  c->add_option("--ced-max", f->ced_max, "Largest error on the curve's axis")
      ->capture_default_str();
  c->add_option("--per-face", f->per_face_csv, "Write each face's errors as CSV");
  c->add_option("--failure-threshold", f->threshold, "Error above which a face is a failure")
      ->capture_default_str();
  c->add_flag("-q,--quiet", f->quiet, "No progress on stderr");
  f->tracking.Add(*c);
  return [f] { return RunEvalLandmarks(*f); };
}

Command RegisterCalibrateDetector(CLI::App& app) {
  auto f = std::make_shared<CalibrateFlags>();
  CLI::App* c =
      app.add_subcommand("calibrate-detector",
                         "Measure each detector's box against the landmark model's box convention");
  c->add_option("dirs", f->dirs, "Folders of images with .pts annotations")->required();
  c->add_flag("-q,--quiet", f->quiet, "No progress on stderr");
  f->tracking.Add(*c);
  return [f] { return RunCalibrate(*f); };
}

}  // namespace avp::cli

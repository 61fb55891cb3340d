// Landmark accuracy on annotated still images, as the 300-W benchmark measures it.
//
// For every image with a 68-point .pts beside it: detect faces, keep the detection on the
// annotated face (BoxMatchesShape), fit the landmarks as tracking does after a detection, and
// score the normalised mean error (mean point distance / outer-eye-corner distance 36-45).
// Alongside, dlib's documented use runs on the same images in the same process: its HOG
// detector, and dlib::shape_predictor on the HOG box. Faces the HOG detector finds are the
// "same faces" on which the two are compared like for like.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/core/types.h"
#include "avpuppet/detection/face_detector.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::eval {

struct LabelledImage {
  std::filesystem::path image;
  std::filesystem::path pts;
};

// Images (jpg, png, ...) that have a .pts of the same stem, from the given folders (not
// recursive), sorted. Throws std::runtime_error naming the folder if one is missing or holds
// no annotated image.
std::vector<LabelledImage> FindLabelledImages(const std::vector<std::filesystem::path>& dirs);

struct FaceResult {
  std::filesystem::path image;
  std::optional<detection::DetectorBackend> detected_by;  // ours; nullopt: missed
  double nme = 0.0;                                       // ours, when detected
  std::optional<double> dlib_nme;             // dlib's documented use, when HOG found the face
  std::optional<double> ours_on_hog_box_nme;  // our fit from the same HOG box, refined
};

struct ErrorSummary {
  int count = 0;
  double mean = 0.0;
  double median = 0.0;
  double failure_rate = 0.0;  // share with error > failure_threshold
};

struct LandmarkEvalReport {
  int images = 0;
  double failure_threshold = 0.08;
  int detected = 0;              // ours
  int dlib_detected = 0;         // HOG alone
  ErrorSummary ours;             // all faces we detect
  ErrorSummary ours_same_faces;  // the faces HOG finds, from our pipeline's own detection
  ErrorSummary dlib_same_faces;  // dlib's documented use on those faces
  std::vector<FaceResult> faces;

  double DetectionRate() const { return images ? double(detected) / images : 0.0; }
  double DlibDetectionRate() const { return images ? double(dlib_detected) / images : 0.0; }
};

struct LandmarkEvalOptions {
  tracking::TrackingOptions tracking;
  double failure_threshold = 0.08;
  std::function<void(int done, int total)> progress;  // images evaluated, of all of them
};

// Every annotation is read first: a .pts that does not read (std::runtime_error, naming it)
// fails before the models are loaded and any image is evaluated.
LandmarkEvalReport EvaluateLandmarks(const std::vector<LabelledImage>& images,
                                     const LandmarkEvalOptions& options);

ErrorSummary Summarise(std::vector<double> errors, double failure_threshold);

// A cumulative error distribution plot (share of faces with error <= x) as a standalone SVG.
struct Curve {
  std::string label;
  std::vector<double> errors;
  int total = 0;  // faces the curve is a share of (missed faces count as failures)
};
std::string CumulativeErrorSvg(const std::vector<Curve>& curves, double max_error);

}  // namespace avp::eval

// Face detection: where in an image are faces, as boxes in the landmark model's convention.
//
// Backends (FaceDetector::Create):
//  - kHog:  dlib's HOG + linear SVM frontal face detector (get_frontal_face_detector). Its boxes
//           are the convention dlib's 68-point model was trained on. Misses faces that fill the
//           frame and strongly turned heads.
//  - kHaar: OpenCV's Viola-Jones cascade from opencv-data (the paper's detector). Finds more
//           faces but its boxes sit higher and larger; they are mapped to the HOG convention with
//           a measured BoxAdjustment (see HaarOptions::to_landmark_box and
//           `avpuppet calibrate-detector`).
//  - kHogThenHaar (default): HOG first; Haar only when HOG finds nothing. Detects more faces
//           than either alone would with HOG's better-placed boxes where it fires.
//
// Thread safety: a FaceDetector instance must be used by one thread at a time.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "avpuppet/core/geometry.h"
#include "avpuppet/core/types.h"

namespace avp::detection {

enum class DetectorBackend { kHog, kHaar, kHogThenHaar };

// "hog", "haar", "hog+haar"; throws std::invalid_argument otherwise.
DetectorBackend ParseDetectorBackend(const std::string& name);
std::string ToString(DetectorBackend backend);

struct Detection {
  Box box;             // in the landmark model's (dlib HOG) box convention, image pixels
  double score = 0.0;  // backend-specific: HOG SVM margin, or Haar neighbour count
  DetectorBackend backend = DetectorBackend::kHog;  // which backend produced it
};

struct HogOptions {
  // Times the image is doubled before scanning; the detector's smallest face is 80x80 px at
  // 0, 40x40 at 1 (and 4x slower).
  int upsample = 0;
  // Added to the SVM's decision threshold; negative finds more faces and more false ones.
  double adjust_threshold = 0.0;
};

struct HaarOptions {
  std::filesystem::path cascade =
      "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml";
  double scale_factor = 1.1;        // pyramid step of cv::CascadeClassifier::detectMultiScale
  int min_neighbors = 3;            // overlapping raw hits needed for a detection
  double min_size_fraction = 0.08;  // smallest face, as a fraction of the image's shorter side
  // Maps a raw cascade box to the landmark model's convention: medians over the 1050 faces of
  // faces300w/train (helen + afw) the alt2 cascade finds, measured by
  // `avpuppet calibrate-detector ../shared/data/faces300w/train/{helen,afw}`; mean IoU with
  // the model's box 0.772 raw, 0.857 mapped. (HOG boxes measured the same way: shift under
  // 1.5%, size 0.986: already the model's convention, so they are not mapped.)
  BoxAdjustment to_landmark_box{0.0032, 0.0551, 0.9065, 0.9065};
};

struct DetectorOptions {
  DetectorBackend backend = DetectorBackend::kHogThenHaar;
  HogOptions hog;
  HaarOptions haar;

  // Empty if valid, else a one-line reason.
  std::string Check() const;
};

class FaceDetector {
 public:
  virtual ~FaceDetector() = default;

  // Throws std::runtime_error if a model file cannot be loaded.
  static std::unique_ptr<FaceDetector> Create(const DetectorOptions& options);

  // All faces found, best first (by the backend's score). Works on BGR and grey images.
  virtual std::vector<Detection> Detect(const Image& image) = 0;
};

// True when the image has almost no contrast (intensity standard deviation under
// `max_stddev` over a sparse grid of samples): a blank frame, such as the grey frames decoders
// emit before the first key frame, where no face can be. Detectors return nothing for it at
// once instead of scanning (a HOG + Haar scan of a GRID frame costs ~20 ms).
bool IsNearlyUniform(const Image& image, double max_stddev = 2.0);

// Which of several detections to follow.
struct FaceChoice {
  enum class Rule { kLargest, kNearestPoint, kLeftmost, kRightmost };
  Rule rule = Rule::kLargest;
  Point2 point;  // kNearestPoint: image pixels

  // "largest", "leftmost", "rightmost" or "X,Y" (nearest to that pixel); throws
  // std::invalid_argument otherwise.
  static FaceChoice Parse(const std::string& text);
};

// Index of the chosen detection, or -1 if `detections` is empty.
int ChooseFace(const std::vector<Detection>& detections, const FaceChoice& choice);

// Index of the detection whose centre is nearest `point`, or -1 if empty.
int NearestFace(const std::vector<Detection>& detections, Point2 point);

}  // namespace avp::detection

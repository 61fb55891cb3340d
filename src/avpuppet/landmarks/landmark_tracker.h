// Landmark models: 68 points of one face, given where the face is.
//
// A LandmarkTracker fits the 68-point shape in an image, starting either from a face box (after
// detection) or from the previous frame's shape (while tracking). Backends (Create):
//  - "ert": dlib's ensemble of regression trees (Kazemi & Sullivan 2014) with the 68-point model
//           Debian ships in libdlib-data. Evaluated by our own cascade walker (ErtModel) so the
//           points keep sub-pixel precision, which dlib's integer full_object_detection drops.
//  - "asm": the paper's Active Shape Model (asm_model.h), trained with `avpuppet train-asm`.
//
// Thread safety: Fit* are const and may be called from several threads at once.
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "avpuppet/core/types.h"

namespace avp::landmarks {

inline constexpr const char* kDefaultErtModel =
    "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";

struct LandmarkTrackerOptions {
  std::string backend = "ert";
  std::filesystem::path model = kDefaultErtModel;  // the backend's model file

  std::string Check() const;
};

// The dlib shape_predictor file a dlib baseline runs with next to these options: their own model
// for the ERT backend, dlib's shipped model for any other backend.
std::filesystem::path DlibBaselineModel(const LandmarkTrackerOptions& options);

class LandmarkTracker {
 public:
  virtual ~LandmarkTracker() = default;

  // Throws std::runtime_error naming the model file if it is missing or not a model of this
  // backend, std::invalid_argument for an unknown backend.
  static std::unique_ptr<LandmarkTracker> Create(const LandmarkTrackerOptions& options);

  // Shape of the face in `face_box` (the box convention of dlib's HOG detector).
  virtual Shape68 FitFromBox(const Image& image, const Box& face_box) const = 0;

  // Shape of the face that had shape `previous` in the last frame.
  virtual Shape68 FitFromShape(const Image& image, const Shape68& previous) const {
    return FitFromBox(image, BoxFromShape(previous));
  }

  // The face box this model would start from for a face with this shape: the model's own
  // box convention expressed through landmarks, so detection boxes and tracking boxes agree.
  virtual Box BoxFromShape(const Shape68& shape) const = 0;
};

}  // namespace avp::landmarks

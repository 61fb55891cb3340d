// A dlib shape_predictor model file, evaluated with real-valued boxes and outputs.
//
// dlib::shape_predictor::operator() returns integer pixel positions and takes an integer
// rectangle; speech movements of a few pixels need better. ErtModel reads the same file through
// dlib's own deserialisers and walks the same cascade (initial shape -> T levels of regression
// forests over pixel-difference features, each level indexed relative to the current shape via
// a similarity transform), keeping everything in floating point.
//
// Box convention (dlib's): the unit square of the model's normalised shape space maps to the
// box corners (left, top) and (left + width - 1, top + height - 1).
#pragma once

#include <array>
#include <filesystem>
#include <memory>

#include "avpuppet/core/types.h"

namespace avp::landmarks {

class ErtModel {
 public:
  // Throws std::runtime_error naming the file if it cannot be read as a 68-point model.
  //
  // The first load of a model file writes a flat copy of it into the user's cache folder
  // (UserCacheDir(), "ert-<name>-<hash>.flat", stamped with the file's size and modification
  // time); later loads map that copy instead of deserialising dlib's file, which takes a start
  // from about a second to milliseconds. A stale, damaged or unwritable cache is rebuilt or
  // skipped, never an error: the model then comes from dlib's file as before.
  static ErtModel Load(const std::filesystem::path& path);

  ErtModel(ErtModel&&) noexcept;
  ErtModel& operator=(ErtModel&&) noexcept;
  ~ErtModel();

  // Works on BGR (intensity (b+g+r)/3, as dlib computes it) and grey images.
  Shape68 Predict(const Image& image, const Box& box) const;

  // The model's initial (mean) shape, in the unit box.
  const std::array<Point2, kLandmarkCount>& MeanShape() const { return mean_shape_; }

  // Box whose placement of the mean shape best fits `shape` in least squares (scale and
  // translation, no rotation): where the model expects a face with this shape to be.
  Box BoxFromShape(const Shape68& shape) const;

  // True when Load() mapped the cached flat copy rather than reading dlib's file.
  bool from_cache() const;

 private:
  struct Cascade;
  ErtModel();
  std::unique_ptr<Cascade> cascade_;
  std::array<Point2, kLandmarkCount> mean_shape_{};
};

}  // namespace avp::landmarks

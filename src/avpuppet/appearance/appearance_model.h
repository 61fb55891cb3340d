// A speaker's appearance model: the linear maps from eye and mouth DCT coefficients to eyelid
// closure and tongue parameters, trained from an annotated selection (`avpuppet
// train-appearance`), stored as versioned JSON, and applied per frame.
#pragma once

#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include "avpuppet/appearance/features.h"
#include "avpuppet/appearance/linear_map.h"
#include "avpuppet/appearance/selection_file.h"
#include "avpuppet/core/face_controls.h"
#include "avpuppet/core/types.h"

namespace avp::appearance {

// What the image tells about one frame; NaN where it tells nothing (no map, or the region's crop
// failed).
struct AppearanceReading {
  static constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  bool eyes_measured = false;    // the model has an eyelid map (values NaN where a crop failed)
  bool tongue_measured = false;  // the model has a tongue map
  Eyelids eyelid{kUnknown, kUnknown};                          // closure
  TongueShape tongue{kUnknown, kUnknown, kUnknown, kUnknown};  // jh comes from the jaw
};

struct AppearanceModel {
  static constexpr int kFormatVersion = 1;
  std::string speaker;
  FeatureOptions features;
  // Both eyes share one map (the left eye's patch is mirrored): twice the training samples.
  std::optional<LinearMap> eyelid;
  std::optional<LinearMap> tongue;  // outputs: TongueShape::kChannels
  std::optional<MapReport> eyelid_report;
  std::optional<MapReport> tongue_report;
};

struct AppearanceTrainingOptions {
  CrossValidationOptions cv;
  int min_labels = 10;  // a map needs at least this many labelled items
};

// Trains every map that has labels. Throws std::runtime_error if none has enough.
AppearanceModel TrainAppearance(const Selection& selection, const Annotations& annotations,
                                const AppearanceTrainingOptions& options);

// The cross-validated accuracy, one line per parameter.
std::string FormatAppearanceReport(const AppearanceModel& model);

std::string AppearanceModelToJson(const AppearanceModel& model);
void SaveAppearanceModel(const std::filesystem::path& path, const AppearanceModel& model);
// Throws std::runtime_error naming the file: not a model, a newer version, maps whose sizes do
// not match the stored feature options.
AppearanceModel LoadAppearanceModel(const std::filesystem::path& path);

// One frame. Predictions are clamped to the parameters' ranges (eyelid 0..1, tongue +-3).
// `failures`, if given, receives why a region gave nothing ("eye_l: leaves the image").
AppearanceReading EstimateAppearance(const AppearanceModel& model, const Image& image,
                                     const Shape68& shape, std::string* failures = nullptr);

// EstimateAppearance over a video, frame by frame, keeping count of the frames it could not
// read, for the job's summary.
class AppearanceReader {
 public:
  explicit AppearanceReader(const AppearanceModel& model) : model_(&model) {}
  AppearanceReading Read(const Image& image, const Shape68& shape);
  int unreadable() const { return unreadable_; }
  // "" when every frame was read, else e.g. "12 frames unreadable (first: eye_l: too small
  // (12.0 px < 15 px)); their eyelid or tongue cells are empty".
  std::string Summary() const;

 private:
  const AppearanceModel* model_;
  int unreadable_ = 0;
  std::string first_;
};

}  // namespace avp::appearance

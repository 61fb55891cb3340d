#include "avpuppet/landmarks/landmark_tracker.h"

#include <filesystem>
#include <stdexcept>

#include "avpuppet/landmarks/ert_model.h"

namespace avp::landmarks {
namespace {

class ErtTracker final : public LandmarkTracker {
 public:
  explicit ErtTracker(ErtModel model) : model_(std::move(model)) {}

  Shape68 FitFromBox(const Image& image, const Box& face_box) const override {
    return model_.Predict(image, face_box);
  }

  Box BoxFromShape(const Shape68& shape) const override { return model_.BoxFromShape(shape); }

 private:
  ErtModel model_;
};

}  // namespace

std::string LandmarkTrackerOptions::Check() const {
  if (backend != "ert") return "unknown landmark tracker '" + backend + "' (expected ert)";
  if (model.empty()) return "no landmark model file given";
  return {};
}

std::unique_ptr<LandmarkTracker> LandmarkTracker::Create(const LandmarkTrackerOptions& options) {
  if (std::string error = options.Check(); !error.empty()) throw std::invalid_argument(error);
  if (!std::filesystem::exists(options.model))
    throw std::runtime_error("landmark model not found: " + options.model.string() +
                             (options.model == kDefaultErtModel ? " (install libdlib-data)" : ""));
  return std::make_unique<ErtTracker>(ErtModel::Load(options.model));
}

}  // namespace avp::landmarks

#include "avpuppet/landmarks/landmark_tracker.h"

#include <filesystem>
#include <stdexcept>

#include "avpuppet/landmarks/asm_model.h"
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

class AsmTracker final : public LandmarkTracker {
 public:
  explicit AsmTracker(AsmModel model) : model_(std::move(model)) {}

  Shape68 FitFromBox(const Image& image, const Box& face_box) const override {
    return AsmSearch(model_, image, ShapeInBox(model_, face_box));
  }

  // The previous frame's shape is close: the coarsest level would only blur it.
  Shape68 FitFromShape(const Image& image, const Shape68& previous) const override {
    return AsmSearch(model_, image, previous, model_.levels - 2);
  }

  Box BoxFromShape(const Shape68& shape) const override { return AsmBoxFromShape(model_, shape); }

 private:
  AsmModel model_;
};

}  // namespace

std::string LandmarkTrackerOptions::Check() const {
  if (backend != "ert" && backend != "asm")
    return "unknown landmark tracker '" + backend + "' (expected ert or asm)";
  if (model.empty()) return "no landmark model file given";
  if (backend == "asm" && model == kDefaultErtModel)
    return "--tracker asm needs --tracker-model: an ASM from 'avpuppet train-asm'";
  return {};
}

std::filesystem::path DlibBaselineModel(const LandmarkTrackerOptions& options) {
  return options.backend == "ert" ? options.model : std::filesystem::path(kDefaultErtModel);
}

std::unique_ptr<LandmarkTracker> LandmarkTracker::Create(const LandmarkTrackerOptions& options) {
  if (std::string error = options.Check(); !error.empty()) throw std::invalid_argument(error);
  if (!std::filesystem::exists(options.model))
    throw std::runtime_error("landmark model not found: " + options.model.string() +
                             (options.model == kDefaultErtModel ? " (install libdlib-data)" : ""));
  if (options.backend == "asm") return std::make_unique<AsmTracker>(LoadAsmModel(options.model));
  return std::make_unique<ErtTracker>(ErtModel::Load(options.model));
}

}  // namespace avp::landmarks

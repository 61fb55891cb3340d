// --model and --no-prior, shared by every command that fits a speaker model (params, puppet,
// eval-transfer, eval-closures, stimuli): a speaker's model file from train-model, or a generic
// prior ("generic" for the built-in one, or a prior file from train-prior) that the speaker's
// own frames adapt (articulatory/generic_prior.h); without --model the model is calibrated on
// the input, adapting from the built-in prior when the input is short.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/generic_prior.h"

namespace avp::cli {

struct ModelChoice {
  std::optional<articulatory::ArticulatoryModel> model;  // --model SPEAKER.json
  std::optional<articulatory::GenericPrior> prior;       // --model PRIOR.json
  articulatory::PriorUse use = articulatory::PriorUse::kAuto;

  // Null unless a speaker's model was given.
  const articulatory::ArticulatoryModel* speaker_model() const { return model ? &*model : nullptr; }
  // How a model calibrated on the input uses a prior.
  articulatory::PriorChoice calibration() const { return {use, prior ? &*prior : nullptr}; }
};

struct ModelFlags {
  std::string model;
  bool no_prior = false;

  // `calibrated` says what happens without --model, e.g. "calibrated on the input".
  void Add(CLI::App& command, const std::string& calibrated);
  // Reads the file. Throws std::invalid_argument for --model with --no-prior, and the model and
  // prior files' errors.
  ModelChoice Load() const;
};

}  // namespace avp::cli

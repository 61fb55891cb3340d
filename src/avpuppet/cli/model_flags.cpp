#include "avpuppet/cli/model_flags.h"

#include <stdexcept>

#include "avpuppet/articulatory/model_file.h"

namespace avp::cli {

void ModelFlags::Add(CLI::App& command, const std::string& calibrated) {
  command.add_option("--model", model,
                     "Speaker model from 'avpuppet train-model'; or a generic prior the speaker's "
                     "frames adapt: 'generic' (built in) or a file from 'avpuppet train-prior'. "
                     "Without it, " +
                         calibrated + ", adapting from the built-in prior below " +
                         std::to_string(articulatory::kAdaptBelowFrames) + " frames");
  command.add_flag("--no-prior", no_prior,
                   "Calibrate on the speaker's own frames alone, however short");
}

ModelChoice ModelFlags::Load() const {
  ModelChoice choice;
  if (no_prior) {
    if (!model.empty())
      throw std::invalid_argument(
          "--no-prior is for a model calibrated on the input, not with "
          "--model");
    choice.use = articulatory::PriorUse::kNever;
    return choice;
  }
  if (model.empty()) return choice;
  if (model == "generic") {
    articulatory::BuiltInPrior();  // a build without one fails here, before any work
    choice.use = articulatory::PriorUse::kAlways;
  } else if (articulatory::IsPriorFile(model)) {
    choice.prior = articulatory::LoadPrior(model);
    choice.use = articulatory::PriorUse::kAlways;
  } else {
    choice.model = articulatory::LoadModel(model);
  }
  return choice;
}

}  // namespace avp::cli

// A generic articulatory prior for speakers with little video (issue 16, item 4).
//
// A model calibrated on one 3 s clip learns its guided components from 75 frames, in which a
// few words may never open the jaw wide or round the lips. The prior is what many talkers share:
// the within-talker covariance of head-frame shapes, pooled over talkers: each talker about
// their own mean shape, so identity is not in it, and each talker's covariance divided by their
// speech variance V (the summed variance of the jaw-line and lip coordinates), so that one long
// recording or one talker who exaggerates does not outweigh the rest. A speaker with n frames
// and covariance C_speaker about their own mean gets the model (articulatory_model.h,
// ModelFromStatistics) of
//   C = (s k C_prior + n C_speaker) / (s + n),   k = V(C_speaker) / V(C_prior),
// about their own mean: the speaker's statistics with the prior counted as s frames of speech,
// its directions at the speaker's own amplitude. Calibrating on the speaker alone is s = 0; a
// long recording outweighs the prior.
//
// The prior that ships with avpuppet (BuiltInPrior) is generic_prior.json beside this file,
// compiled in; `avpuppet train-prior` rebuilds it (the command is in the file, "rebuild").
#pragma once

#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/core/types.h"

namespace avp::articulatory {

// The prior's weight s, in frames, unless the prior file says otherwise: 1.6 s of speech at
// 25 fps. Chosen on 30 GRID s1 clips among 25, 40, 75 and 120 with a prior of the other talkers
// (docs/measurements.md, "A generic prior for short clips"): a stronger prior makes the lip
// components the other talkers' rather than the speaker's.
inline constexpr double kDefaultPriorStrength = 40.0;
// A self-calibrated model adapts from the prior when the speaker has fewer frames than this
// (PriorUse::kAuto): 2 minutes at 25 fps, where the prior's share is under 8 %.
inline constexpr int kAdaptBelowFrames = 3000;
// With the prior, a speaker needs only enough frames for a mean shape.
inline constexpr int kMinAdaptFrames = 5;

struct PriorTalker {
  std::string name;
  std::vector<std::string> inputs;
  int frames = 0;  // after outliers were dropped
};

struct GenericPrior {
  static constexpr int kFormatVersion = 1;

  std::vector<PriorTalker> talkers;
  Eigen::VectorXd mean;        // the talkers' head-frame mean shapes, averaged (for reference)
  Eigen::MatrixXd covariance;  // pooled within-talker covariance, head units^2 (at the
                               // talkers' mean speech variance)
  double strength = kDefaultPriorStrength;  // s, frames
  std::string rebuild;                      // the command that built it
  std::string created;                      // ISO 8601 UTC

  // "the generic prior (11 talkers, 9 040 frames)"
  std::string Describe() const;
};

struct TalkerShapes {
  std::string name;
  std::vector<std::string> inputs;
  std::vector<Shape68> shapes;  // the talker's successful frames
};

// The summed variance of the jaw-line and lip coordinates (the points of jaw1 and lips1).
double SpeechVariance(const Eigen::MatrixXd& covariance);

// Throws std::invalid_argument for no talkers, or a talker with fewer than kMinTrainingFrames
// frames or whose jaw and lips never move (named).
GenericPrior BuildGenericPrior(std::span<const TalkerShapes> talkers,
                               double outlier_z = TrainingOptions{}.outlier_z);

// The speaker's model adapted from the prior (the blend above, with prior.strength). Needs
// kMinAdaptFrames shapes; otherwise the errors of TrainModel. The provenance records the prior.
ArticulatoryModel AdaptModel(const GenericPrior& prior, std::span<const Shape68> shapes,
                             const TrainingOptions& options);

enum class PriorUse {
  kAuto,    // adapt from the prior below kAdaptBelowFrames frames, else the speaker alone
  kAlways,  // adapt from the prior whatever the length (--model generic, --model PRIOR.json)
  kNever,   // the speaker alone (TrainModel; --no-prior)
};
// How a model calibrated on the speaker's own frames uses a prior, and which (null: the
// built-in one).
struct PriorChoice {
  PriorUse use = PriorUse::kAuto;
  const GenericPrior* prior = nullptr;
};
// A model calibrated on the speaker's own frames, with or without the prior as `choice` says.
ArticulatoryModel CalibrateSpeaker(std::span<const Shape68> shapes, const TrainingOptions& options,
                                   const PriorChoice& choice = {});

// The prior compiled into avpuppet (generic_prior.json).
const GenericPrior& BuiltInPrior();

// Its file is read and written by model_file.h (PriorFromJson, LoadPrior, SavePrior).

}  // namespace avp::articulatory

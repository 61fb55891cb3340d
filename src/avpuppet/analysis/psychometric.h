// Psychometric functions of an identification task: proportion correct against SNR, fitted per
// participant and modality by maximum likelihood, and the audiovisual benefit they give.
//
// The model (Wichmann & Hill 2001, with the logistic as F):
//
//   psi(x) = gamma + (1 - gamma - lambda) F(x),   F(x) = 1 / (1 + exp(-beta (x - alpha)))
//
// x the SNR in dB, gamma the floor (the chance level of the task: 1/5 for five alternatives, a
// guess), lambda the lapse rate (0 unless fitted; then bounded), alpha the speech reception
// threshold (SRT): the SNR where psi is midway between its floor gamma and its ceiling
// 1 - lambda, and beta the slope parameter (1/dB); the slope of psi itself at the threshold is
// (1 - gamma - lambda) beta / 4 (proportion per dB). With gamma = lambda = 0 this is the binomial
// GLM with logit link, logit psi = beta x - beta alpha (checked against R's glm).
//
// Confidence intervals are Wald intervals from the observed information (the negative Hessian
// of the log-likelihood at the maximum) and, beside them, parametric bootstrap percentile
// intervals (Efron & Tibshirani 1993; as psignifit and quickpsy give): counts drawn from the
// fitted function at each tested level with the trials there, refitted, many times. With the
// few trials per level of a participant, the bootstrap's are the ones to trust (a threshold's
// sampling distribution is skewed; Wald's is symmetric by construction). A Clear level (no noise)
// is x = +infinity, psi = 1 - lambda: it informs the lapse rate and is left out when no lapse is
// fitted (one error there would make the likelihood 0).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/analysis/scores.h"
#include "avpuppet/core/conditions.h"

namespace avp::analysis {

// The trials at one noise level.
struct LevelCount {
  Snr snr;
  int trials = 0;
  int correct = 0;
};

struct PsychometricOptions {
  double floor = 0.2;               // gamma: chance, as a proportion, in [0, 1)
  std::optional<double> max_lapse;  // fit lambda in [0, max_lapse] (e.g. 0.06); none: lambda = 0
  double confidence = 0.95;         // of the intervals, in (0, 1)
  int max_iterations = 100;         // Newton steps at most
  int bootstrap = 1000;             // parametric bootstrap samples (0: Wald intervals only)
  std::uint64_t seed = 1;           // of the bootstrap's draws (FitParticipants: per fit)

  // False with the reason in *error for a value out of range.
  bool Check(std::string* error) const;
};

struct Interval {
  double low = 0.0, high = 0.0;
};

// psi(x) of the model above; x = nullopt (Clear) gives 1 - lapse.
double PsychometricValue(const Snr& snr, double threshold_db, double slope_per_db, double floor,
                         double lapse);

struct PsychometricFit {
  bool usable = false;  // a maximum was found inside the plausible range, with its information
  std::string note;     // why not usable, or what to know (threshold outside the tested SNRs)
  double floor = 0.0;
  double threshold_db = 0.0;    // alpha
  double slope_per_db = 0.0;    // beta
  double lapse = 0.0;           // lambda
  bool lapse_at_bound = false;  // lambda at 0 or max_lapse: held fixed for the intervals
  // Not usable because the step from floor to ceiling lies between two tested SNRs: the slope
  // is undefined, the threshold (threshold_db) is between those two.
  bool steep = false;
  std::optional<double> threshold_se, slope_se, lapse_se;
  std::optional<Interval> threshold_ci, slope_ci;  // Wald
  // The parametric bootstrap (options.bootstrap samples): percentile intervals, and each
  // sample's threshold, for the intervals of differences. A steep refit counts with its
  // threshold, and its slope as infinite (the slope's interval's upper end may then be +inf);
  // a refit without a threshold (no rise with SNR, not bracketed) is NaN and left out.
  std::optional<Interval> threshold_boot_ci, slope_boot_ci;
  std::vector<double> threshold_samples;
  int bootstrap_usable = 0;  // samples whose refit was usable
  int bootstrap_steep = 0;   // and steep
  double log_likelihood = 0.0;
  int iterations = 0;
  int trials = 0;  // those fitted
  int levels = 0;  // noise levels fitted
  // The slope of psi at the threshold: (1 - floor - lapse) beta / 4, proportion per dB.
  double SlopeAtThreshold() const { return (1 - floor - lapse) * slope_per_db / 4; }
};

// Fits the model to the counts (levels with no trials ignored). Throws std::invalid_argument if
// the options fail Check(). An unusable fit (fewer than two noise levels, a threshold the data
// do not bracket) comes back with usable = false and the reason in `note`.
PsychometricFit FitPsychometric(const std::vector<LevelCount>& levels,
                                const PsychometricOptions& options);

// The log-likelihood (binomial, without the constant) at (alpha, beta, lambda), and its gradient
// and Hessian in that order, for the fit and its tests.
struct LogLikelihood {
  double value = 0.0;
  double gradient[3] = {0, 0, 0};
  double hessian[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
};
LogLikelihood PsychometricLogLikelihood(const std::vector<LevelCount>& levels, double floor,
                                        double threshold_db, double slope_per_db, double lapse);

// One participant's fit in one modality, their trials pooled over vowels.
struct ParticipantPsychometric {
  std::string group;
  std::string participant;
  Modality modality = Modality::kHAO;
  std::vector<LevelCount> levels;  // Clear first, as Snr orders them
  PsychometricFit fit;
};
std::vector<ParticipantPsychometric> FitParticipants(const std::vector<CellScore>& cells,
                                                     const PsychometricOptions& options);

// The audiovisual benefit of one face for one participant: threshold(AO) - threshold(AV), in dB
// (positive: seeing the face lowers the SNR needed). The interval treats the two fits as
// independent (SE = the root sum of their squares).
struct AvBenefit {
  std::string group;
  std::string participant;
  Modality auditory = Modality::kHAO;  // HAO or AAO
  Modality visual = Modality::kHAV;    // HAV or AAV
  double benefit_db = 0.0;
  std::optional<double> se;
  std::optional<Interval> ci;  // Wald: the two fits' SEs combined
  std::optional<Interval>
      boot_ci;  // percentiles of the two fits' bootstrap thresholds' differences
};
// Per face, over participants: the mean benefit and its t interval (n - 1 df; none for one).
struct AvBenefitSummary {
  Modality auditory = Modality::kHAO;
  Modality visual = Modality::kHAV;
  int participants = 0;
  double mean_db = 0.0;
  std::optional<double> sd;
  std::optional<Interval> ci;
};
// Every participant with a usable fit in both modalities of a face (HAO and HAV, AAO and AAV).
std::vector<AvBenefit> AudiovisualBenefits(const std::vector<ParticipantPsychometric>& fits,
                                           double confidence);
std::vector<AvBenefitSummary> SummariseBenefits(const std::vector<AvBenefit>& benefits,
                                                double confidence);

}  // namespace avp::analysis

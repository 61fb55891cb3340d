// A logistic mixed model of trial correctness (modality x SNR x vowel fixed effects, random
// intercepts for participant and item, random slopes of seeing the face where they converge),
// fitted by R's lme4 (glmer, Laplace approximation, bobyqa): the trials are written to a CSV in a
// scratch folder, `Rscript` runs the script the binary carries (glmm.R, compiled in; it documents
// the model, the reference levels and the order in which random structures are tried), and its
// results are read back. Wald odds ratios and intervals are computed here from the estimates.
//
// Thread safety: none needed; each call has its own scratch folder.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "avpuppet/analysis/answers.h"

namespace avp::analysis {

struct GlmmOptions {
  std::string rscript = "Rscript";  // the program, looked up on PATH unless it has a '/'
  double confidence = 0.95;         // of the odds ratios' intervals
};

// One fixed effect on the log-odds scale and as an odds ratio.
struct FixedEffect {
  std::string term;  // lme4's name: "(Intercept)", "modalityHAV", "modalityHAV:snr-6", ...
  double estimate = 0.0, se = 0.0, z = 0.0, p = 0.0;
  double odds_ratio = 0.0, odds_ratio_low = 0.0, odds_ratio_high = 0.0;  // exp(b +- z se)
};

// A random-effect variance (term2 empty) or correlation (term2 the other term).
struct RandomEffect {
  std::string group;  // participant or item
  std::string term;   // (Intercept) or view
  std::string term2;
  double variance = 0.0;    // or the covariance, for a correlation row
  double sd_or_corr = 0.0;  // SD, or the correlation
};

// One random structure tried: converged, warning, singular or error, with why.
struct GlmmAttempt {
  std::string random;
  std::string status;
  std::string message;
};

struct GlmmResult {
  std::string formula;     // lme4's, of the model reported
  bool converged = false;  // without a warning and not singular
  std::vector<FixedEffect> fixed;
  std::vector<RandomEffect> random;
  std::vector<GlmmAttempt> attempts;  // in the order tried; the last is the one reported
  std::vector<std::string> warnings;  // of the model reported
  int observations = 0;
  double log_likelihood = 0.0, aic = 0.0;
  std::string lme4_version, r_version;
  std::string trials_csv;  // the table it was fitted on (glmm.R's input)
};

// The R script (glmm.R).
std::string_view GlmmScript();

// participant,item,modality,snr,vowel,correct: one row per test trial, time-outs as wrong.
std::string GlmmTrialsCsv(const AnswerSet& answers);

// Throws std::runtime_error with one line if `options.rscript` cannot run or R has no lme4.
void CheckGlmmAvailable(const GlmmOptions& options);

// Fits the model. Throws std::runtime_error (one line) if R or lme4 is missing or no model
// could be fitted.
GlmmResult FitGlmm(const AnswerSet& answers, const GlmmOptions& options);

}  // namespace avp::analysis

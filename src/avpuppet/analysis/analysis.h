// The whole analysis of an answers table, as the paper's section 4.2: scores, confusion
// matrices, the relative visual contribution, and a repeated-measures ANOVA per group with
// the design checked first.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "avpuppet/analysis/answers.h"
#include "avpuppet/analysis/glmm.h"
#include "avpuppet/analysis/psychometric.h"
#include "avpuppet/analysis/rm_anova.h"
#include "avpuppet/analysis/scores.h"

namespace avp::analysis {

struct AnalysisOptions {
  // Run the ANOVA on a group whose cells (participant x modality x vowel x noise) hold
  // different numbers of trials, each cell's score weighing the same. Off: such a group is
  // reported and not analysed. A missing cell always stops the group's ANOVA.
  bool allow_unequal_trials = false;
  // Psychometric functions: fit a lapse rate in [0, max_lapse] (informed by the Clear trials);
  // none: the ceiling is 1. The floor is always chance (1 / the response alternatives).
  std::optional<double> max_lapse;
  double confidence = 0.95;                         // of every interval reported
  int bootstrap = PsychometricOptions{}.bootstrap;  // the psychometric fits' (0: none)
};

// One group's design and, if it is balanced, its ANOVA. Factors with a single level in the
// group (e.g. only one vowel) are left out of the ANOVA and named in `notes`.
struct GroupAnova {
  std::string group;
  std::vector<std::string> participants;
  std::vector<Modality> modalities;
  std::vector<std::string> vowels;
  std::vector<Snr> snrs;
  int min_trials = 0;  // per cell, over the group
  int max_trials = 0;
  std::vector<std::string> design_problems;  // missing cells, unequal trial counts
  std::vector<std::string> notes;
  std::vector<WithinFactor> factors;  // those in the ANOVA
  bool ran = false;
  std::string refusal;  // why not, when !ran
  std::vector<AnovaEffect> effects;
};

// Checks the group's design and runs the ANOVA on the cell scores (proportions correct).
GroupAnova AnalyseGroup(const std::vector<CellScore>& cells, const std::string& group,
                        const AnalysisOptions& options);

struct Analysis {
  AnswerSet answers;
  double chance = 0.0;  // 1 / number of response alternatives
  std::vector<CellScore> cells;
  std::vector<ScoreSummary> by_modality;
  std::vector<ScoreSummary> by_modality_snr;
  std::vector<ScoreSummary> by_modality_vowel;
  std::vector<ScoreSummary> by_modality_vowel_snr;
  std::vector<ConfusionMatrix> confusions;
  std::vector<VisualContribution> visual_contribution;
  std::vector<GroupAnova> anovas;                     // one per group, in name order
  PsychometricOptions psychometric_options;           // what the fits below used
  std::vector<ParticipantPsychometric> psychometric;  // per participant and modality
  std::vector<AvBenefit> av_benefit;                  // per participant and face
  std::vector<AvBenefitSummary> av_benefit_summary;   // per face
  std::string psychometric_note;                      // why there are no fits, if none
  std::optional<GlmmResult> glmm;                     // set by the caller (FitGlmm runs R)
};

Analysis Analyse(AnswerSet answers, const AnalysisOptions& options);

}  // namespace avp::analysis

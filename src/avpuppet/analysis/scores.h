// Identification scores, confusion matrices and the relative visual contribution of an
// identification experiment (Gibert et al. 2013, section 4.2). Scores are proportions (0..1);
// a time-out counts as a wrong answer in every score but is no response in a confusion matrix.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "avpuppet/analysis/answers.h"

namespace avp::analysis {

// One participant's trials in one condition (modality x vowel x noise).
struct CellScore {
  std::string participant;
  std::string group;
  Modality modality = Modality::kHAO;
  std::string vowel;
  Snr snr;
  int trials = 0;
  int correct = 0;
  int timeouts = 0;
  double score() const { return trials > 0 ? double(correct) / trials : 0.0; }
};

// Every (participant, modality, vowel, noise) with trials, sorted by group, participant,
// modality, vowel, noise (Clear first).
std::vector<CellScore> ScoreCells(const AnswerSet& answers);

// Which factors a summary keeps apart; the others are pooled within each participant.
enum SummaryBy : unsigned { kByModality = 1, kByVowel = 2, kBySnr = 4 };

// Mean and SD over participants of each participant's score (trials pooled over the factors
// not in `by`). sd is the sample SD (n - 1), nullopt for a single participant.
struct ScoreSummary {
  std::optional<Modality> modality;
  std::optional<std::string> vowel;
  std::optional<Snr> snr;
  int participants = 0;
  int trials = 0;
  double mean = 0.0;
  std::optional<double> sd;
};
std::vector<ScoreSummary> SummariseScores(const std::vector<CellScore>& cells, unsigned by);

// Rows = presented consonant, columns = response, both in `consonants` order; counts exclude
// time-outs, which are counted per presented consonant instead. As the paper's Table 1.
struct ConfusionMatrix {
  Modality modality = Modality::kHAO;
  std::string vowel;
  std::vector<std::string> consonants;
  std::vector<std::vector<int>> counts;  // [presented][response]
  std::vector<int> trials;               // per presented consonant, time-outs included
  std::vector<int> timeouts;
  // Share of the consonant's trials identified correctly (a time-out is wrong).
  double Score(std::size_t presented) const;
};
// One matrix per modality and vowel present, in modality then vowel order, over all SNRs and
// participants.
std::vector<ConfusionMatrix> ConfusionMatrices(const AnswerSet& answers);

// C_RV = 1 - (C_N - C_S) / (1 - C_A) (Ouni et al. 2007): C_N the natural face's auditory-visual
// score, C_S the synthetic face's, C_A the auditory-only score, all proportions. Undefined
// (nullopt, with the reason in *why) when C_A = 1: audio alone is perfect, so there is no
// visual contribution to share.
std::optional<double> RelativeVisualContribution(double c_n, double c_s, double c_a,
                                                 std::string* why);

// Per noise level: C_N = mean HAV score, C_S = mean AAV score, C_A = mean of the HAO and AAO
// scores (each a mean over participants, pooled over vowels). `note` says why c_rv is missing.
struct VisualContribution {
  Snr snr;
  std::optional<double> c_n, c_s, c_a, c_rv;
  std::string note;
};
std::vector<VisualContribution> VisualContributionBySnr(const std::vector<CellScore>& cells);

}  // namespace avp::analysis

// A simulated identification experiment with known psychometric functions, for the analysis
// tests: each trial is identified with probability (1 - lapse) F(snr) (the logistic of
// psychometric.h with the participant's threshold and the slope), otherwise answered by a
// uniform guess among the consonants, so proportion correct follows psi with chance as the
// floor. Seeded (SplitMix64): the same answers with every standard library.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "avpuppet/core/conditions.h"

namespace avp::analysis::testing {

struct SimulatedExperiment {
  std::vector<std::string> consonants = {"b", "d", "g", "v", "z"};
  std::vector<std::string> vowels = {"a", "i"};
  std::vector<double> snrs_db = {-18, -12, -6, 0};
  bool clear = true;               // a Clear level too (identified with probability 1 - lapse)
  int participants_per_group = 4;  // groups "human" (HAO, HAV) and "avatar" (AAO, AAV)
  int repetitions = 2;             // per consonant, vowel, modality and noise level
  int speakers = 2;                // items: consonant x vowel x speaker, spread over repetitions
  // The group-level threshold per modality (HAO, HAV, AAO, AAV order), dB.
  std::array<double, kModalityCount> threshold_db = {-8, -13, -8, -11};
  double participant_spread_db = 1.5;  // participant i's thresholds shifted evenly over +-this
  double slope_per_db = 0.35;
  double lapse = 0.0;
  std::uint64_t seed = 1;
};

// "h1".."hN" in group human, "a1".."aN" in group avatar.
std::vector<std::string> SimulatedParticipants(const SimulatedExperiment& e);
// The threshold the participant's answers were drawn with.
double SimulatedThreshold(const SimulatedExperiment& e, const std::string& participant,
                          Modality modality);
// answers.csv text (the experiment's export format), with one practice row per participant.
std::string SimulatedAnswersCsv(const SimulatedExperiment& e);

}  // namespace avp::analysis::testing

#include "avpuppet/analysis/scores.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <tuple>

namespace avp::analysis {
namespace {

// A cell's sort key: group, participant, modality (enum order), vowel, noise (Clear first).
using CellKey = std::tuple<std::string, std::string, int, std::string, Snr>;

bool KeyLess(const CellKey& a, const CellKey& b) {
  if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) < std::get<0>(b);
  if (std::get<1>(a) != std::get<1>(b)) return std::get<1>(a) < std::get<1>(b);
  if (std::get<2>(a) != std::get<2>(b)) return std::get<2>(a) < std::get<2>(b);
  if (std::get<3>(a) != std::get<3>(b)) return std::get<3>(a) < std::get<3>(b);
  return std::get<4>(a) < std::get<4>(b);
}

}  // namespace

std::vector<CellScore> ScoreCells(const AnswerSet& answers) {
  std::map<CellKey, CellScore, decltype(&KeyLess)> cells(&KeyLess);
  for (const Answer& a : answers.answers) {
    const CellKey key{a.group, a.participant, static_cast<int>(a.modality), a.vowel, a.snr};
    auto [it, fresh] = cells.try_emplace(key);
    CellScore& c = it->second;
    if (fresh) {
      c.participant = a.participant;
      c.group = a.group;
      c.modality = a.modality;
      c.vowel = a.vowel;
      c.snr = a.snr;
    }
    ++c.trials;
    c.correct += a.correct;
    c.timeouts += a.timed_out();
  }
  std::vector<CellScore> out;
  for (auto& [key, cell] : cells) out.push_back(std::move(cell));
  return out;
}

std::vector<ScoreSummary> SummariseScores(const std::vector<CellScore>& cells, unsigned by) {
  // (modality, vowel, snr) with the unused ones blanked -> participant -> (correct, trials).
  using Key = std::tuple<int, std::string, Snr>;
  const auto less = [](const Key& a, const Key& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) < std::get<0>(b);
    if (std::get<1>(a) != std::get<1>(b)) return std::get<1>(a) < std::get<1>(b);
    return std::get<2>(a) < std::get<2>(b);
  };
  std::map<Key, std::map<std::string, std::pair<int, int>>, decltype(less)> groups(less);
  for (const CellScore& c : cells) {
    const Key key{by & kByModality ? static_cast<int>(c.modality) : -1,
                  by & kByVowel ? c.vowel : std::string(), by & kBySnr ? c.snr : Snr{}};
    auto& [correct, trials] = groups[key][c.group + "\n" + c.participant];
    correct += c.correct;
    trials += c.trials;
  }
  std::vector<ScoreSummary> out;
  for (const auto& [key, participants] : groups) {
    ScoreSummary s;
    if (by & kByModality) s.modality = static_cast<Modality>(std::get<0>(key));
    if (by & kByVowel) s.vowel = std::get<1>(key);
    if (by & kBySnr) s.snr = std::get<2>(key);
    s.participants = static_cast<int>(participants.size());
    std::vector<double> scores;
    for (const auto& [who, ct] : participants) {
      scores.push_back(double(ct.first) / ct.second);
      s.trials += ct.second;
    }
    double sum = 0.0;
    for (double v : scores) sum += v;
    s.mean = sum / scores.size();
    if (scores.size() > 1) {
      double ss = 0.0;
      for (double v : scores) ss += (v - s.mean) * (v - s.mean);
      s.sd = std::sqrt(ss / (scores.size() - 1));
    }
    out.push_back(std::move(s));
  }
  return out;
}

double ConfusionMatrix::Score(std::size_t presented) const {
  return trials[presented] > 0 ? double(counts[presented][presented]) / trials[presented] : 0.0;
}

std::vector<ConfusionMatrix> ConfusionMatrices(const AnswerSet& answers) {
  const std::vector<std::string>& consonants = answers.consonants;
  const auto index = [&](const std::string& c) {
    return static_cast<std::size_t>(std::lower_bound(consonants.begin(), consonants.end(), c) -
                                    consonants.begin());
  };
  std::map<std::pair<int, std::string>, ConfusionMatrix> matrices;
  for (const Answer& a : answers.answers) {
    auto [it, fresh] = matrices.try_emplace({static_cast<int>(a.modality), a.vowel});
    ConfusionMatrix& m = it->second;
    if (fresh) {
      m.modality = a.modality;
      m.vowel = a.vowel;
      m.consonants = consonants;
      m.counts.assign(consonants.size(), std::vector<int>(consonants.size(), 0));
      m.trials.assign(consonants.size(), 0);
      m.timeouts.assign(consonants.size(), 0);
    }
    const std::size_t row = index(a.consonant);
    ++m.trials[row];
    if (a.timed_out())
      ++m.timeouts[row];
    else
      ++m.counts[row][index(a.response)];
  }
  std::vector<ConfusionMatrix> out;
  for (auto& [key, m] : matrices) out.push_back(std::move(m));
  return out;
}

std::optional<double> RelativeVisualContribution(double c_n, double c_s, double c_a,
                                                 std::string* why) {
  // Scores are counts over counts: C_A = 1 is exact when every audio-only answer was right.
  if (c_a >= 1.0 - 1e-12) {
    if (why) *why = "undefined: C_A = 1 (audio alone was perfect, no visual contribution to share)";
    return std::nullopt;
  }
  return 1.0 - (c_n - c_s) / (1.0 - c_a);
}

std::vector<VisualContribution> VisualContributionBySnr(const std::vector<CellScore>& cells) {
  std::map<Snr, std::array<std::optional<double>, kModalityCount>> by_snr;
  for (const ScoreSummary& s : SummariseScores(cells, kByModality | kBySnr))
    by_snr[*s.snr][static_cast<std::size_t>(*s.modality)] = s.mean;
  std::vector<VisualContribution> out;
  for (const auto& [snr, score] : by_snr) {
    VisualContribution v;
    v.snr = snr;
    v.c_n = score[static_cast<std::size_t>(Modality::kHAV)];
    v.c_s = score[static_cast<std::size_t>(Modality::kAAV)];
    const auto& hao = score[static_cast<std::size_t>(Modality::kHAO)];
    const auto& aao = score[static_cast<std::size_t>(Modality::kAAO)];
    if (hao && aao) v.c_a = (*hao + *aao) / 2;
    std::string missing;
    for (Modality m : kAllModalities)
      if (!score[static_cast<std::size_t>(m)])
        missing += (missing.empty() ? "" : ", ") + std::string(ModalityName(m));
    if (!missing.empty())
      v.note = "undefined: no " + missing + " trials at this noise level";
    else
      v.c_rv = RelativeVisualContribution(*v.c_n, *v.c_s, *v.c_a, &v.note);
    out.push_back(std::move(v));
  }
  return out;
}

}  // namespace avp::analysis

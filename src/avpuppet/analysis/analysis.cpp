#include "avpuppet/analysis/analysis.h"

#include <algorithm>
#include <set>

namespace avp::analysis {
namespace {

std::string CellName(Modality m, const std::string& vowel, const Snr& snr) {
  return std::string(ModalityName(m)) + " /" + vowel + "/ " + SnrLabel(snr);
}

template <typename T>
int IndexOf(const std::vector<T>& values, const T& value) {
  return static_cast<int>(std::find(values.begin(), values.end(), value) - values.begin());
}

}  // namespace

GroupAnova AnalyseGroup(const std::vector<CellScore>& cells, const std::string& group,
                        const AnalysisOptions& options) {
  GroupAnova g;
  g.group = group;
  std::set<std::string> participants, vowels;
  std::set<int> modalities;
  std::set<Snr> snrs;
  std::vector<const CellScore*> mine;
  for (const CellScore& c : cells)
    if (c.group == group) {
      mine.push_back(&c);
      participants.insert(c.participant);
      modalities.insert(static_cast<int>(c.modality));
      vowels.insert(c.vowel);
      snrs.insert(c.snr);
    }
  g.participants.assign(participants.begin(), participants.end());
  for (int m : modalities) g.modalities.push_back(static_cast<Modality>(m));
  g.vowels.assign(vowels.begin(), vowels.end());
  g.snrs.assign(snrs.begin(), snrs.end());

  // Every participant in every cell, with the same number of trials.
  const std::size_t nm = g.modalities.size(), nv = g.vowels.size(), ns = g.snrs.size();
  const std::size_t per_participant = nm * nv * ns;
  std::vector<const CellScore*> grid(g.participants.size() * per_participant, nullptr);
  const auto at = [&](int p, int m, int v, int s) -> const CellScore*& {
    return grid[((std::size_t(p) * nm + std::size_t(m)) * nv + std::size_t(v)) * ns +
                std::size_t(s)];
  };
  g.min_trials = mine.empty() ? 0 : mine.front()->trials;
  g.max_trials = g.min_trials;
  const CellScore *fewest = nullptr, *most = nullptr;
  for (const CellScore* c : mine) {
    at(IndexOf(g.participants, c->participant), IndexOf(g.modalities, c->modality),
       IndexOf(g.vowels, c->vowel), IndexOf(g.snrs, c->snr)) = c;
    if (!fewest || c->trials < fewest->trials) fewest = c;
    if (!most || c->trials > most->trials) most = c;
  }
  if (fewest) g.min_trials = fewest->trials, g.max_trials = most->trials;
  int missing = 0;
  std::vector<std::string> examples;
  for (std::size_t p = 0; p < g.participants.size(); ++p)
    for (std::size_t m = 0; m < nm; ++m)
      for (std::size_t v = 0; v < nv; ++v)
        for (std::size_t s = 0; s < ns; ++s)
          if (!at(int(p), int(m), int(v), int(s))) {
            ++missing;
            if (examples.size() < 5)
              examples.push_back("participant " + g.participants[p] + " has no trials in " +
                                 CellName(g.modalities[m], g.vowels[v], g.snrs[s]));
          }
  if (missing > 0) {
    for (const std::string& e : examples) g.design_problems.push_back(e);
    if (missing > int(examples.size()))
      g.design_problems.push_back("... " + std::to_string(missing - int(examples.size())) +
                                  " more missing cells");
  }
  if (fewest && g.min_trials != g.max_trials)
    g.design_problems.push_back(
        "cells hold different numbers of trials: " + std::to_string(g.min_trials) +
        " (e.g. participant " + fewest->participant + ", " +
        CellName(fewest->modality, fewest->vowel, fewest->snr) + ") to " +
        std::to_string(g.max_trials) + " (participant " + most->participant + ", " +
        CellName(most->modality, most->vowel, most->snr) + ")");

  const std::vector<std::pair<std::string, std::size_t>> all_factors = {
      {"modality", nm}, {"vowel", nv}, {"noise", ns}};
  for (const auto& [name, levels] : all_factors) {
    if (levels >= 2)
      g.factors.push_back({name, static_cast<int>(levels)});
    else
      g.notes.push_back("factor " + name + " has a single level in this group: left out");
  }
  if (missing > 0) {
    g.refusal = "not run: " + std::to_string(missing) +
                " missing cell(s); a repeated-measures ANOVA needs every participant in every "
                "cell (modality x vowel x noise)";
  } else if (g.min_trials != g.max_trials && !options.allow_unequal_trials) {
    g.refusal =
        "not run: cells hold " + std::to_string(g.min_trials) + " to " +
        std::to_string(g.max_trials) +
        " trials; rerun with --allow-unequal-trials to analyse the cell scores all the same";
  } else if (g.participants.size() < 2) {
    g.refusal = "not run: a single participant";
  } else if (g.factors.empty()) {
    g.refusal = "not run: no factor has two levels or more";
  }
  if (!g.refusal.empty()) return g;

  // Columns in row-major order over the factors kept (the last fastest).
  Eigen::MatrixXd y(Eigen::Index(g.participants.size()), Eigen::Index(per_participant));
  for (std::size_t p = 0; p < g.participants.size(); ++p)
    for (std::size_t m = 0; m < nm; ++m)
      for (std::size_t v = 0; v < nv; ++v)
        for (std::size_t s = 0; s < ns; ++s)
          y(Eigen::Index(p), Eigen::Index((m * nv + v) * ns + s)) =
              at(int(p), int(m), int(v), int(s))->score();
  g.effects = RepeatedMeasuresAnova(g.factors, y);
  g.ran = true;
  return g;
}

Analysis Analyse(AnswerSet answers, const AnalysisOptions& options) {
  Analysis a;
  a.answers = std::move(answers);
  a.chance = 1.0 / double(a.answers.consonants.size());
  a.cells = ScoreCells(a.answers);
  a.by_modality = SummariseScores(a.cells, kByModality);
  a.by_modality_snr = SummariseScores(a.cells, kByModality | kBySnr);
  a.by_modality_vowel = SummariseScores(a.cells, kByModality | kByVowel);
  a.by_modality_vowel_snr = SummariseScores(a.cells, kByModality | kByVowel | kBySnr);
  a.confusions = ConfusionMatrices(a.answers);
  a.visual_contribution = VisualContributionBySnr(a.cells);
  std::set<std::string> groups;
  for (const CellScore& c : a.cells) groups.insert(c.group);
  for (const std::string& g : groups) a.anovas.push_back(AnalyseGroup(a.cells, g, options));
  a.psychometric_options.floor = a.chance;
  a.psychometric_options.max_lapse = options.max_lapse;
  a.psychometric_options.confidence = options.confidence;
  a.psychometric_options.bootstrap = options.bootstrap;
  std::string why;
  if (!a.psychometric_options.Check(&why)) {
    a.psychometric_note = "no psychometric functions: " + why;
    return a;
  }
  a.psychometric = FitParticipants(a.cells, a.psychometric_options);
  a.av_benefit = AudiovisualBenefits(a.psychometric, options.confidence);
  a.av_benefit_summary = SummariseBenefits(a.av_benefit, options.confidence);
  return a;
}

}  // namespace avp::analysis

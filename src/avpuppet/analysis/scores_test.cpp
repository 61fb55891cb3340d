#include "avpuppet/analysis/scores.h"

#include <gtest/gtest.h>

#include <array>
#include <fstream>

#include "avpuppet/analysis/analysis.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::analysis {
namespace {

// Gibert et al. 2013, Table 1 (paper text, lines ~617-635): responses to HAV and AAV by vowel,
// collapsed over SNR and participants. [vowel a, i, u][presented b d g v z][response b d g v z].
using Matrix = std::array<std::array<int, 5>, 5>;
constexpr std::array<Matrix, 3> kHav = {{
    {{{187, 4, 1, 0, 0},
      {1, 141, 48, 0, 2},
      {0, 3, 169, 0, 20},
      {1, 0, 0, 187, 4},
      {0, 11, 4, 37, 140}}},
    {{{185, 4, 1, 2, 0},
      {0, 145, 23, 1, 23},
      {0, 19, 172, 1, 0},
      {1, 1, 1, 189, 0},
      {0, 1, 1, 26, 164}}},
    {{{156, 6, 2, 28, 0},
      {1, 125, 59, 0, 6},
      {1, 34, 147, 0, 9},
      {0, 0, 1, 189, 2},
      {0, 2, 1, 1, 188}}},
}};
constexpr std::array<Matrix, 3> kAav = {{
    {{{149, 21, 3, 28, 7},
      {3, 148, 36, 6, 15},
      {1, 12, 170, 1, 24},
      {12, 22, 10, 137, 26},
      {1, 11, 24, 17, 155}}},
    {{{143, 26, 7, 25, 7},
      {3, 133, 49, 7, 16},
      {4, 39, 152, 2, 11},
      {13, 38, 21, 110, 26},
      {1, 12, 43, 31, 121}}},
    {{{84, 27, 23, 52, 22},
      {4, 154, 19, 4, 27},
      {1, 56, 79, 12, 60},
      {11, 14, 14, 130, 39},
      {1, 7, 9, 9, 182}}},
}};
constexpr std::array<const char*, 5> kConsonants = {"b", "d", "g", "v", "z"};
constexpr std::array<const char*, 3> kVowels = {"a", "i", "u"};
constexpr std::array<const char*, 4> kSnrs = {"", "-6", "-12", "-18"};

// answers.csv rows for one modality: each (vowel, consonant) row of the table is spread over
// participants x 4 SNRs x 2 items x 2 repetitions in that order, the responses in column order.
// Three rows of the table hold one answer less than the caption's maximum (HAV /u/ d and g:
// 191 of 192; AAV /a/ v: 207 of 208): the missing answers are time-outs, which the confusion
// matrix leaves out; they fill the last slots.
void AppendRows(std::string& csv, const std::array<Matrix, 3>& table, const char* modality,
                const char* group, const char* prefix, int participants) {
  for (int v = 0; v < 3; ++v) {
    std::array<std::vector<int>, 5> responses;  // per presented consonant, one per slot
    for (int c = 0; c < 5; ++c)
      for (int r = 0; r < 5; ++r)
        for (int k = 0; k < table[std::size_t(v)][std::size_t(c)][std::size_t(r)]; ++k)
          responses[std::size_t(c)].push_back(r);
    for (int c = 0; c < 5; ++c) {
      ASSERT_LE(responses[std::size_t(c)].size(), 16u * participants);
      responses[std::size_t(c)].resize(16u * participants, -1);  // -1: time-out
    }
    for (int p = 0; p < participants; ++p) {
      int trial = 0;
      for (int s = 0; s < 4; ++s)
        for (int item = 1; item <= 2; ++item)
          for (int rep = 0; rep < 2; ++rep)
            for (int c = 0; c < 5; ++c) {
              const int slot = ((p * 4 + s) * 2 + (item - 1)) * 2 + rep;
              const int r = responses[std::size_t(c)][std::size_t(slot)];
              const std::string presented = kConsonants[std::size_t(c)];
              const bool timeout = r < 0;
              csv += std::string(prefix) + std::to_string(p + 1) + "," + group + "," +
                     std::to_string(v + 1) + "," + std::to_string(++trial) + "," +
                     kVowels[std::size_t(v)] + "," + presented + "," + kVowels[std::size_t(v)] +
                     presented + kVowels[std::size_t(v)] + "_" + std::to_string(item) + "," +
                     modality + "," + kSnrs[std::size_t(s)] + "," +
                     (timeout ? "" : kConsonants[std::size_t(r)]) + "," + (r == c ? "1" : "0") +
                     "," + (timeout ? "" : "1234") + "\n";
            }
    }
  }
}

TEST(ConfusionMatrices, ThePapersTable1ComesBackExactly) {
  testing::TempDir dir;
  std::string csv =
      "participant,group,block,trial,vowel,consonant,item,modality,snr_db,response,correct,"
      "rt_ms\n";
  AppendRows(csv, kHav, "HAV", "human", "h", 12);
  AppendRows(csv, kAav, "AAV", "avatar", "s", 13);
  std::ofstream(dir / "answers.csv") << csv;
  const AnswerSet answers = ReadAnswers(dir / "answers.csv");
  ASSERT_EQ(answers.answers.size(), 3u * 5 * (192 + 208));
  EXPECT_EQ(answers.timeouts, 3);

  const std::vector<ConfusionMatrix> matrices = ConfusionMatrices(answers);
  ASSERT_EQ(matrices.size(), 6u);  // HAV a i u, AAV a i u
  for (const ConfusionMatrix& m : matrices) {
    ASSERT_TRUE(m.modality == Modality::kHAV || m.modality == Modality::kAAV);
    const auto& table = m.modality == Modality::kHAV ? kHav : kAav;
    const int max = m.modality == Modality::kHAV ? 192 : 208;  // the caption's maxima
    const std::size_t v = std::size_t(m.vowel[0] == 'a' ? 0 : m.vowel[0] == 'i' ? 1 : 2);
    ASSERT_EQ(m.consonants, (std::vector<std::string>{"b", "d", "g", "v", "z"}));
    for (std::size_t i = 0; i < 5; ++i) {
      for (std::size_t j = 0; j < 5; ++j)
        EXPECT_EQ(m.counts[i][j], table[v][i][j])
            << ModalityName(m.modality) << " /" << m.vowel << "/ " << i << "," << j;
      int answered = 0;
      for (int count : table[v][i]) answered += count;
      EXPECT_EQ(m.trials[i], max);
      EXPECT_EQ(m.timeouts[i], max - answered);
      EXPECT_DOUBLE_EQ(m.Score(i), double(table[v][i][i]) / max);
    }
  }
  // The per-consonant scores the paper discusses: /b/ in /u/ is below half for AAV.
  EXPECT_LT(matrices[5].Score(0), 0.5);
  EXPECT_NEAR(matrices[5].Score(0), 84.0 / 208, 1e-15);
  EXPECT_EQ(matrices[2].timeouts, (std::vector<int>{0, 1, 1, 0, 0}));  // HAV /u/
  EXPECT_EQ(matrices[3].timeouts, (std::vector<int>{0, 0, 0, 1, 0}));  // AAV /a/

  // Identification scores follow from the same answers: HAV /a/ pooled = diagonal / total.
  const Analysis a = Analyse(answers, {});
  for (const ScoreSummary& s : a.by_modality_vowel)
    if (s.modality == Modality::kHAV && s.vowel == "a") {
      EXPECT_EQ(s.participants, 12);
      EXPECT_NEAR(s.mean, (187 + 141 + 169 + 187 + 140) / 960.0, 1e-12);
    }
  // Only AV modalities: C_RV is undefined and says why; each group's ANOVA drops modality.
  for (const VisualContribution& v : a.visual_contribution) {
    EXPECT_FALSE(v.c_rv.has_value());
    EXPECT_NE(v.note.find("no HAO, AAO trials"), std::string::npos) << v.note;
  }
  ASSERT_EQ(a.anovas.size(), 2u);
  for (const GroupAnova& g : a.anovas) {
    EXPECT_TRUE(g.ran) << g.refusal;
    ASSERT_EQ(g.factors.size(), 2u);
    EXPECT_EQ(g.factors[0].name, "vowel");
    ASSERT_EQ(g.notes.size(), 1u);
    EXPECT_NE(g.notes[0].find("modality has a single level"), std::string::npos);
  }
}

TEST(RelativeVisualContribution, HandComputedCases) {
  std::string why;
  // 1 - (0.9 - 0.7) / (1 - 0.5) = 1 - 0.4
  EXPECT_NEAR(*RelativeVisualContribution(0.9, 0.7, 0.5, &why), 0.6, 1e-15);
  // The synthetic face as good as the natural one: 1; no better than audio: 0.
  EXPECT_NEAR(*RelativeVisualContribution(0.8, 0.8, 0.3, &why), 1.0, 1e-15);
  EXPECT_NEAR(*RelativeVisualContribution(0.75, 0.25, 0.5, &why), 0.0, 1e-15);
  // 1 - (0.6 - 0.45) / (1 - 0.4) = 1 - 0.25
  EXPECT_NEAR(*RelativeVisualContribution(0.6, 0.45, 0.4, &why), 0.75, 1e-15);
  EXPECT_TRUE(why.empty());
  EXPECT_FALSE(RelativeVisualContribution(1.0, 1.0, 1.0, &why).has_value());
  EXPECT_NE(why.find("C_A = 1"), std::string::npos);
}

// One participant per modality: `correct` of 10 trials in each (modality, SNR).
std::vector<CellScore> Cells(const std::vector<std::tuple<Modality, Snr, int>>& scores) {
  std::vector<CellScore> cells;
  for (const auto& [m, snr, correct] : scores) {
    CellScore c;
    c.participant = std::string(ModalityName(m)) + "-person";
    c.group = m == Modality::kHAO || m == Modality::kHAV ? "human" : "avatar";
    c.modality = m;
    c.vowel = "a";
    c.snr = snr;
    c.trials = 10;
    c.correct = correct;
    cells.push_back(c);
  }
  return cells;
}

TEST(VisualContributionBySnr, FromScoresPerNoiseLevel) {
  const Snr clear{}, minus6{-6.0};
  const auto cells = Cells({{Modality::kHAV, minus6, 9},
                            {Modality::kAAV, minus6, 7},
                            {Modality::kHAO, minus6, 4},
                            {Modality::kAAO, minus6, 6},
                            {Modality::kHAV, clear, 10},
                            {Modality::kAAV, clear, 10},
                            {Modality::kHAO, clear, 10},
                            {Modality::kAAO, clear, 10}});
  const auto v = VisualContributionBySnr(cells);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].snr, clear);  // Clear first
  EXPECT_FALSE(v[0].c_rv.has_value());
  EXPECT_NE(v[0].note.find("C_A = 1"), std::string::npos);
  EXPECT_NEAR(*v[0].c_a, 1.0, 1e-15);
  // C_N 0.9, C_S 0.7, C_A (0.4 + 0.6) / 2 = 0.5 -> 0.6
  EXPECT_NEAR(*v[1].c_n, 0.9, 1e-15);
  EXPECT_NEAR(*v[1].c_s, 0.7, 1e-15);
  EXPECT_NEAR(*v[1].c_a, 0.5, 1e-15);
  EXPECT_NEAR(*v[1].c_rv, 0.6, 1e-12);
}

TEST(SummariseScores, MeanAndSampleSdOverParticipants) {
  std::vector<CellScore> cells;
  for (int p = 0; p < 3; ++p)
    for (const char* vowel : {"a", "i"}) {
      CellScore c;
      c.participant = "p" + std::to_string(p);
      c.group = "human";
      c.modality = Modality::kHAV;
      c.vowel = vowel;
      c.trials = 10;
      c.correct = 4 + p * 2 + (vowel[0] == 'a' ? 2 : 0);  // p0: 6,4  p1: 8,6  p2: 10,8
      cells.push_back(c);
    }
  const auto by_modality = SummariseScores(cells, kByModality);
  ASSERT_EQ(by_modality.size(), 1u);
  EXPECT_EQ(by_modality[0].participants, 3);
  EXPECT_EQ(by_modality[0].trials, 60);
  EXPECT_NEAR(by_modality[0].mean, 0.7, 1e-12);  // 0.5, 0.7, 0.9
  EXPECT_NEAR(*by_modality[0].sd, 0.2, 1e-12);
  const auto by_vowel = SummariseScores(cells, kByModality | kByVowel);
  ASSERT_EQ(by_vowel.size(), 2u);
  EXPECT_EQ(*by_vowel[0].vowel, "a");
  EXPECT_NEAR(by_vowel[0].mean, 0.8, 1e-12);
}

}  // namespace
}  // namespace avp::analysis

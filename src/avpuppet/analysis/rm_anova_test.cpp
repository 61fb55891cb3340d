#include "avpuppet/analysis/rm_anova.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "avpuppet/analysis/analysis.h"

namespace avp::analysis {
namespace {

Eigen::MatrixXd RandomScores(int n, int cells, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd y(n, cells);
  for (int i = 0; i < n; ++i) {
    const double subject = g(rng);
    for (int j = 0; j < cells; ++j) y(i, j) = subject + 0.3 * j * (j % 2 ? -1 : 1) + g(rng);
  }
  return y;
}

TEST(FUpperTail, MatchesClosedForms) {
  EXPECT_NEAR(FUpperTail(1.0, 1.0, 1.0), 0.5, 1e-14);
  // F(2, d): P(F > x) = (1 + 2x/d)^(-d/2).
  EXPECT_NEAR(FUpperTail(3.0, 2.0, 10.0), std::pow(1.6, -5.0), 1e-14);
  EXPECT_NEAR(FUpperTail(0.7, 2.0, 7.5), std::pow(1 + 1.4 / 7.5, -3.75), 1e-14);
}

TEST(RepeatedMeasuresAnova, OneWayMatchesTheClassicalSumsOfSquares) {
  const int n = 9, k = 4;
  const Eigen::MatrixXd y = RandomScores(n, k, 3);
  const auto effects = RepeatedMeasuresAnova({{"noise", k}}, y);
  ASSERT_EQ(effects.size(), 1u);
  const double grand = y.mean();
  double ss_cond = 0, ss_subj = 0, ss_total = 0;
  for (int j = 0; j < k; ++j) ss_cond += n * std::pow(y.col(j).mean() - grand, 2);
  for (int i = 0; i < n; ++i) ss_subj += k * std::pow(y.row(i).mean() - grand, 2);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < k; ++j) ss_total += std::pow(y(i, j) - grand, 2);
  const double ss_error = ss_total - ss_cond - ss_subj;
  const AnovaEffect& e = effects[0];
  EXPECT_EQ(e.name, "noise");
  EXPECT_NEAR(e.ss, ss_cond, 1e-10);
  EXPECT_NEAR(e.ss_error, ss_error, 1e-10);
  EXPECT_EQ(e.df_num, 3);
  EXPECT_EQ(e.df_den, 24);
  const double f = (ss_cond / 3) / (ss_error / 24);
  EXPECT_NEAR(*e.f, f, 1e-10);
  EXPECT_NEAR(*e.p, FUpperTail(f, 3, 24), 1e-14);
  EXPECT_NEAR(e.partial_eta2, ss_cond / (ss_cond + ss_error), 1e-12);
  EXPECT_GE(e.gg_epsilon, 1.0 / 3 - 1e-12);
  EXPECT_LE(e.gg_epsilon, 1.0 + 1e-12);
  EXPECT_GT(*e.gg_p, *e.p);  // fewer df: a larger p
  ASSERT_TRUE(e.mauchly.has_value());
  EXPECT_GT(e.mauchly->w, 0.0);
  EXPECT_LE(e.mauchly->w, 1.0);
  EXPECT_EQ(e.mauchly->df, 5);
}

TEST(RepeatedMeasuresAnova, TwoWayInteractionMatchesTheClassicalFormula) {
  const int n = 7, a = 2, b = 3;
  const Eigen::MatrixXd y = RandomScores(n, a * b, 11);  // column = j * b + l
  const auto effects = RepeatedMeasuresAnova({{"modality", a}, {"vowel", b}}, y);
  ASSERT_EQ(effects.size(), 3u);
  EXPECT_EQ(effects[0].name, "modality");
  EXPECT_EQ(effects[1].name, "vowel");
  EXPECT_EQ(effects[2].name, "modality:vowel");
  const auto m = [&](int i, int j, int l) { return y(i, j * b + l); };
  const auto mean_over = [&](auto pick) {
    double s = 0;
    int count = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < a; ++j)
        for (int l = 0; l < b; ++l)
          if (pick(i, j, l)) s += m(i, j, l), ++count;
    return s / count;
  };
  const double grand = y.mean();
  double ss_ab = 0, ss_abs = 0;
  for (int j = 0; j < a; ++j)
    for (int l = 0; l < b; ++l) {
      const double yjl = mean_over([&](int, int jj, int ll) { return jj == j && ll == l; });
      const double yj = mean_over([&](int, int jj, int) { return jj == j; });
      const double yl = mean_over([&](int, int, int ll) { return ll == l; });
      ss_ab += n * std::pow(yjl - yj - yl + grand, 2);
      for (int i = 0; i < n; ++i) {
        const double yij = mean_over([&](int ii, int jj, int) { return ii == i && jj == j; });
        const double yil = mean_over([&](int ii, int, int ll) { return ii == i && ll == l; });
        const double yi = mean_over([&](int ii, int, int) { return ii == i; });
        ss_abs += std::pow(m(i, j, l) - yjl - yij - yil + yj + yl + yi - grand, 2);
      }
    }
  EXPECT_NEAR(effects[2].ss, ss_ab, 1e-10);
  EXPECT_NEAR(effects[2].ss_error, ss_abs, 1e-10);
  EXPECT_EQ(effects[2].df_num, 2);
  EXPECT_EQ(effects[2].df_den, 12);
  // A two-level factor has one df: epsilon 1, the corrected p is the p, no Mauchly test.
  EXPECT_EQ(effects[0].gg_epsilon, 1.0);
  EXPECT_EQ(*effects[0].gg_p, *effects[0].p);
  EXPECT_FALSE(effects[0].mauchly.has_value());
}

TEST(RepeatedMeasuresAnova, ExactSphericityGivesEpsilonOneAndMauchlyWOne) {
  // Contrast scores with equal variances and no covariance (an orthonormal basis of the
  // contrasts other than the ANOVA's own: epsilon does not depend on the basis).
  const int n = 4, k = 3;
  Eigen::MatrixXd z(n, 2);
  z << 1, 1, -1, 1, 1, -1, -1, -1;
  Eigen::MatrixXd c(2, 3);
  c << 1 / std::sqrt(2.0), -1 / std::sqrt(2.0), 0, 1 / std::sqrt(6.0), 1 / std::sqrt(6.0),
      -2 / std::sqrt(6.0);
  Eigen::MatrixXd y = z * c;
  const Eigen::Vector4d subject(0.3, -0.1, 0.5, 0.2);
  const Eigen::RowVector3d level(0.5, 0.8, 0.2);
  for (int i = 0; i < n; ++i) y.row(i) += level + Eigen::RowVector3d::Constant(subject(i));
  const auto effects = RepeatedMeasuresAnova({{"vowel", k}}, y);
  EXPECT_NEAR(effects[0].gg_epsilon, 1.0, 1e-12);
  EXPECT_NEAR(*effects[0].gg_p, *effects[0].p, 1e-12);
  ASSERT_TRUE(effects[0].mauchly.has_value());
  EXPECT_NEAR(effects[0].mauchly->w, 1.0, 1e-12);
  EXPECT_NEAR(effects[0].mauchly->p, 1.0, 1e-12);
}

TEST(RepeatedMeasuresAnova, RejectsWrongShapes) {
  EXPECT_THROW(RepeatedMeasuresAnova({{"a", 2}, {"b", 3}}, Eigen::MatrixXd::Zero(4, 5)),
               std::invalid_argument);
  EXPECT_THROW(RepeatedMeasuresAnova({{"a", 3}}, Eigen::MatrixXd::Zero(1, 3)),
               std::invalid_argument);
  EXPECT_THROW(RepeatedMeasuresAnova({{"a", 1}}, Eigen::MatrixXd::Zero(4, 1)),
               std::invalid_argument);
}

// Cells of a group: participants x 2 modalities x 2 vowels x 3 noise levels, 10 trials each.
std::vector<CellScore> Design(int participants) {
  std::vector<CellScore> cells;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> correct(2, 10);
  for (int p = 0; p < participants; ++p)
    for (Modality m : {Modality::kHAO, Modality::kHAV})
      for (const char* v : {"a", "i"})
        for (const Snr& s : {Snr{}, Snr{-6.0}, Snr{-12.0}}) {
          CellScore c;
          c.participant = "p" + std::to_string(p);
          c.group = "human";
          c.modality = m;
          c.vowel = v;
          c.snr = s;
          c.trials = 10;
          c.correct = correct(rng);
          cells.push_back(c);
        }
  return cells;
}

TEST(AnalyseGroup, BalancedDesignRunsAllSevenEffects) {
  const GroupAnova g = AnalyseGroup(Design(5), "human", {});
  ASSERT_TRUE(g.ran) << g.refusal;
  EXPECT_TRUE(g.design_problems.empty());
  ASSERT_EQ(g.effects.size(), 7u);
  EXPECT_EQ(g.effects[6].name, "modality:vowel:noise");
  EXPECT_EQ(g.effects[2].df_num, 2);
  EXPECT_EQ(g.effects[2].df_den, 8);
}

TEST(AnalyseGroup, MissingCellIsReportedAndTheAnovaRefused) {
  auto cells = Design(5);
  cells.erase(cells.begin() + 13);  // p1, HAO, /a/, -6 dB
  const GroupAnova g = AnalyseGroup(cells, "human", {.allow_unequal_trials = true});
  EXPECT_FALSE(g.ran);
  EXPECT_NE(g.refusal.find("1 missing cell"), std::string::npos) << g.refusal;
  ASSERT_FALSE(g.design_problems.empty());
  EXPECT_EQ(g.design_problems[0], "participant p1 has no trials in HAO /a/ -6 dB");
}

TEST(AnalyseGroup, UnequalTrialCountsNeedTheFlag) {
  auto cells = Design(5);
  cells[20].trials = 12;
  const GroupAnova refused = AnalyseGroup(cells, "human", {});
  EXPECT_FALSE(refused.ran);
  EXPECT_NE(refused.refusal.find("10 to 12 trials"), std::string::npos) << refused.refusal;
  EXPECT_NE(refused.refusal.find("--allow-unequal-trials"), std::string::npos);
  const GroupAnova allowed = AnalyseGroup(cells, "human", {.allow_unequal_trials = true});
  EXPECT_TRUE(allowed.ran);
  EXPECT_FALSE(allowed.design_problems.empty());  // still reported
}

}  // namespace
}  // namespace avp::analysis

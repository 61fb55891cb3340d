#include "avpuppet/analysis/psychometric.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "avpuppet/analysis/testing/simulated_answers.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/video/ffprobe.h"

namespace avp::analysis {
namespace {

const std::vector<LevelCount> kLevels = {
    {Snr(), 40, 38}, {Snr(0), 40, 35}, {Snr(-6), 40, 26}, {Snr(-12), 40, 13}, {Snr(-18), 40, 9}};

TEST(PsychometricLogLikelihood, DerivativesMatchFiniteDifferences) {
  const double theta[3] = {-8.3, 0.31, 0.04};
  const auto at = [&](const double* t) {
    return PsychometricLogLikelihood(kLevels, 0.2, t[0], t[1], t[2]);
  };
  const LogLikelihood ll = at(theta);
  for (int a = 0; a < 3; ++a) {
    const double h = 1e-5;
    double up[3] = {theta[0], theta[1], theta[2]}, down[3] = {theta[0], theta[1], theta[2]};
    up[a] += h, down[a] -= h;
    const LogLikelihood lu = at(up), ld = at(down);
    EXPECT_NEAR(ll.gradient[a], (lu.value - ld.value) / (2 * h),
                1e-5 * (1 + std::abs(ll.gradient[a])));
    for (int b = 0; b < 3; ++b)
      EXPECT_NEAR(ll.hessian[a][b], (lu.gradient[b] - ld.gradient[b]) / (2 * h),
                  1e-5 * (1 + std::abs(ll.hessian[a][b])))
          << a << "," << b;
  }
}

// Two levels and two parameters: the maximum fits both proportions exactly. 8/20 at -10 dB and
// 16/20 at 0 dB with a floor of 0.2 give F = (0.4 - 0.2) / 0.8 = 1/4 and (0.8 - 0.2) / 0.8 =
// 3/4: logit F = -ln 3 and +ln 3, so alpha = -5 dB (midway) and beta = 2 ln 3 / 10 per dB.
TEST(FitPsychometric, HandCheckedTwoLevelCase) {
  const PsychometricFit fit = FitPsychometric({{Snr(-10), 20, 8}, {Snr(0), 20, 16}}, {});
  ASSERT_TRUE(fit.usable) << fit.note;
  EXPECT_NEAR(fit.threshold_db, -5.0, 1e-9);
  EXPECT_NEAR(fit.slope_per_db, std::log(3.0) / 5, 1e-9);
  EXPECT_DOUBLE_EQ(fit.lapse, 0.0);
  EXPECT_NEAR(fit.SlopeAtThreshold(), 0.8 * std::log(3.0) / 5 / 4, 1e-9);
  // At an exact fit the score term vanishes and the information is sum_i w_i d_i d_i^T, with
  // w_i = n_i / (p_i (1 - p_i)) and d_i = dpsi/d(alpha, beta) = 0.8 F(1 - F) (-beta, x_i - alpha)
  // = 0.15 (-beta, -+5).
  const double beta = std::log(3.0) / 5, w1 = 20 / (0.4 * 0.6), w2 = 20 / (0.8 * 0.2);
  Eigen::Matrix2d information;
  information << 0.0225 * beta * beta * (w1 + w2), -0.0225 * beta * 5 * (w2 - w1),
      -0.0225 * beta * 5 * (w2 - w1), 0.0225 * 25 * (w1 + w2);
  const Eigen::Matrix2d covariance = information.inverse();
  ASSERT_TRUE(fit.threshold_se && fit.slope_se);
  EXPECT_NEAR(*fit.threshold_se, std::sqrt(covariance(0, 0)), 1e-7);
  EXPECT_NEAR(*fit.slope_se, std::sqrt(covariance(1, 1)), 1e-9);
  EXPECT_NEAR(fit.threshold_ci->low, -5.0 - 1.959963984540054 * *fit.threshold_se, 1e-9);
  EXPECT_NEAR(fit.threshold_ci->high, -5.0 + 1.959963984540054 * *fit.threshold_se, 1e-9);
}

// Without floor and lapse the model is R's glm(cbind(k, n - k) ~ snr, binomial): alpha =
// -b0 / b1, beta = b1, and (the logit being canonical) the observed information is glm's.
TEST(FitPsychometric, MatchesRGlmWithoutFloor) {
  const std::vector<LevelCount> levels = {
      {Snr(-21), 30, 2}, {Snr(-15), 30, 7}, {Snr(-9), 30, 13}, {Snr(-3), 30, 22}, {Snr(3), 30, 28}};
  PsychometricOptions options;
  options.floor = 0;
  const PsychometricFit fit = FitPsychometric(levels, options);
  ASSERT_TRUE(fit.usable) << fit.note;
  std::string x, k, n;
  for (const LevelCount& l : levels)
    x += (x.empty() ? "" : ",") + SnrCell(l.snr),
        k += (k.empty() ? "" : ",") + std::to_string(l.correct),
        n += (n.empty() ? "" : ",") + std::to_string(l.trials);
  const std::string code =
      "x <- c(" + x + "); k <- c(" + k + "); n <- c(" + n +
      "); m <- glm(cbind(k, n - k) ~ x, family = binomial(link = 'logit'), control = "
      "glm.control(epsilon = 1e-14, maxit = 100)); b <- coef(m); v <- vcov(m); "
      "g <- c(-1 / b[2], b[1] / b[2]^2); "
      "cat(sprintf('%.17g', c(-b[1] / b[2], b[2], sqrt(t(g) %*% v %*% g), sqrt(v[2, 2]))))";
  const video::ProgramResult r = video::RunProgram({"Rscript", "-e", code});
  ASSERT_EQ(r.status, 0) << r.last_error_line << " (scripts/setup installs R)";
  std::istringstream in(r.out);
  double alpha, beta, alpha_se, beta_se;
  ASSERT_TRUE(in >> alpha >> beta >> alpha_se >> beta_se) << r.out;
  EXPECT_NEAR(fit.threshold_db, alpha, 1e-6);
  EXPECT_NEAR(fit.slope_per_db, beta, 1e-6);
  EXPECT_NEAR(*fit.threshold_se, alpha_se, 1e-6);
  EXPECT_NEAR(*fit.slope_se, beta_se, 1e-6);
  std::printf(
      "glm: alpha %.9f dB, beta %.9f /dB, SEs %.9f %.9f; |ours - glm|: %.2g %.2g, SEs %.2g %.2g\n",
      alpha, beta, alpha_se, beta_se, std::abs(fit.threshold_db - alpha),
      std::abs(fit.slope_per_db - beta), std::abs(*fit.threshold_se - alpha_se),
      std::abs(*fit.slope_se - beta_se));
}

// A simulated experiment with many trials per level: the fits recover the thresholds and the
// slope the answers were drawn with, within their intervals for nearly all participants.
TEST(FitParticipants, RecoversSimulatedThresholdsAndSlope) {
  analysis::testing::SimulatedExperiment e;
  e.repetitions = 12;
  e.snrs_db = {-21, -17, -13, -9, -5, -1};
  const avp::testing::TempDir dir;
  std::ofstream(dir / "answers.csv") << analysis::testing::SimulatedAnswersCsv(e);
  const AnswerSet answers = ReadAnswers(dir / "answers.csv");
  PsychometricOptions options;
  const std::vector<ParticipantPsychometric> fits = FitParticipants(ScoreCells(answers), options);
  ASSERT_EQ(fits.size(), 16u);
  int inside = 0;
  double slope_sum = 0, error_sum = 0, worst = 0;
  for (const ParticipantPsychometric& p : fits) {
    ASSERT_TRUE(p.fit.usable) << p.participant << ": " << p.fit.note;
    const double truth = analysis::testing::SimulatedThreshold(e, p.participant, p.modality);
    EXPECT_NEAR(p.fit.threshold_db, truth, 2.0) << p.participant << " " << ModalityName(p.modality);
    inside += truth >= p.fit.threshold_ci->low && truth <= p.fit.threshold_ci->high;
    error_sum += std::abs(p.fit.threshold_db - truth);
    worst = std::max(worst, std::abs(p.fit.threshold_db - truth));
    slope_sum += p.fit.slope_per_db;
  }
  std::printf(
      "16 fits: mean |SRT - truth| %.2f dB, largest %.2f dB; %d of 16 intervals hold "
      "the truth; mean slope %.3f /dB (truth %.3f)\n",
      error_sum / 16, worst, inside, slope_sum / 16, e.slope_per_db);
  EXPECT_GE(inside, 13);  // 95 % intervals: 15.2 of 16 expected
  EXPECT_NEAR(slope_sum / 16, e.slope_per_db, 0.06);
  const std::vector<AvBenefit> benefits = AudiovisualBenefits(fits, 0.95);
  ASSERT_EQ(benefits.size(), 8u);
  const std::vector<AvBenefitSummary> summary = SummariseBenefits(benefits, 0.95);
  ASSERT_EQ(summary.size(), 2u);
  EXPECT_EQ(summary[0].auditory, Modality::kHAO);
  EXPECT_NEAR(summary[0].mean_db, 5.0, 1.0);  // -8 - -13
  EXPECT_NEAR(summary[1].mean_db, 3.0, 1.0);  // -8 - -11
  std::printf(
      "AV benefit: HAO -> HAV %.2f dB [%.2f, %.2f] (truth 5), AAO -> AAV %.2f dB "
      "[%.2f, %.2f] (truth 3)\n",
      summary[0].mean_db, summary[0].ci->low, summary[0].ci->high, summary[1].mean_db,
      summary[1].ci->low, summary[1].ci->high);
  EXPECT_LT(summary[0].ci->low, summary[0].mean_db);
  EXPECT_GT(summary[0].ci->high, summary[0].mean_db);
}

// The parametric bootstrap's intervals on simulated participants of a few trials per level
// (5 SNRs x 12 trials, a floor of 1/5): they hold the true threshold about as often as their
// level says, are asymmetric where the data are (unlike Wald's), come back the same for the
// same seed, and the benefit's is made of two fits' independent draws.
TEST(FitPsychometric, BootstrapIntervalsHoldTheTruthAtTheirLevel) {
  const double alpha = -9.0, beta = 0.35, floor = 0.2;
  const std::vector<double> snrs = {-21, -15, -9, -3, 3};
  std::mt19937_64 random(20261225);
  PsychometricOptions options;
  options.bootstrap = 400;
  int datasets = 0, boot_inside = 0, wald_inside = 0, asymmetric = 0;
  for (int d = 0; d < 200; ++d) {
    std::vector<LevelCount> levels;
    for (double x : snrs) {
      std::binomial_distribution<int> binomial(12,
                                               PsychometricValue(Snr(x), alpha, beta, floor, 0));
      levels.push_back({Snr(x), 12, binomial(random)});
    }
    options.seed = static_cast<std::uint64_t>(d) + 1;
    const PsychometricFit fit = FitPsychometric(levels, options);
    if (!fit.usable || !fit.threshold_boot_ci) continue;
    ++datasets;
    EXPECT_EQ(fit.threshold_samples.size(), 400u);
    EXPECT_LE(fit.threshold_boot_ci->low, fit.threshold_boot_ci->high);
    boot_inside += alpha >= fit.threshold_boot_ci->low && alpha <= fit.threshold_boot_ci->high;
    wald_inside += alpha >= fit.threshold_ci->low && alpha <= fit.threshold_ci->high;
    const double below = fit.threshold_db - fit.threshold_boot_ci->low;
    const double above = fit.threshold_boot_ci->high - fit.threshold_db;
    asymmetric += std::abs(below - above) > 0.2 * (below + above);
  }
  std::printf(
      "bootstrap 95%% intervals hold the true SRT in %d of %d datasets, Wald's in %d; %d "
      "bootstrap intervals are asymmetric by over 20%%\n",
      boot_inside, datasets, wald_inside, asymmetric);
  // With 12 trials per level a fifth of the datasets jump from floor to ceiling between two
  // SNRs: those fits are not usable (no slope), and have no intervals.
  ASSERT_GE(datasets, 150);
  EXPECT_GE(boot_inside, 0.90 * datasets);
  EXPECT_LE(boot_inside, 0.99 * datasets);
  EXPECT_GT(asymmetric, 0);

  // Deterministic for a seed; another seed draws other samples.
  options.seed = 7;
  const PsychometricFit a = FitPsychometric(kLevels, options),
                        b = FitPsychometric(kLevels, options);
  ASSERT_TRUE(a.threshold_boot_ci && b.threshold_boot_ci);
  EXPECT_EQ(a.threshold_samples, b.threshold_samples);
  options.seed = 8;
  EXPECT_NE(FitPsychometric(kLevels, options).threshold_samples, a.threshold_samples);
  options.bootstrap = 0;
  EXPECT_FALSE(FitPsychometric(kLevels, options).threshold_boot_ci);
  options.bootstrap = 5;
  std::string error;
  EXPECT_FALSE(options.Check(&error));
}

TEST(FitParticipants, EachFitDrawsItsOwnBootstrapAndTheBenefitHasABootstrapInterval) {
  analysis::testing::SimulatedExperiment e;
  e.repetitions = 12;
  e.snrs_db = {-21, -17, -13, -9, -5, -1};
  const avp::testing::TempDir dir;
  std::ofstream(dir / "answers.csv") << analysis::testing::SimulatedAnswersCsv(e);
  PsychometricOptions options;
  options.bootstrap = 300;
  const std::vector<ParticipantPsychometric> fits =
      FitParticipants(ScoreCells(ReadAnswers(dir / "answers.csv")), options);
  for (std::size_t i = 1; i < fits.size(); ++i)
    EXPECT_NE(fits[i].fit.threshold_samples, fits[0].fit.threshold_samples) << i;
  const std::vector<AvBenefit> benefits = AudiovisualBenefits(fits, 0.95);
  ASSERT_EQ(benefits.size(), 8u);
  for (const AvBenefit& b : benefits) {
    ASSERT_TRUE(b.boot_ci && b.ci) << b.participant;
    EXPECT_LT(b.boot_ci->low, b.benefit_db + 0.5) << b.participant;
    EXPECT_GT(b.boot_ci->high, b.benefit_db - 0.5) << b.participant;
    // About as wide as the Wald interval of two independent fits (not the narrower one of
    // correlated draws).
    const double ratio = (b.boot_ci->high - b.boot_ci->low) / (b.ci->high - b.ci->low);
    EXPECT_GT(ratio, 0.6) << b.participant;
    EXPECT_LT(ratio, 1.6) << b.participant;
  }
}

TEST(FitPsychometric, LapseFittedFromClearAndHeldInItsBound) {
  PsychometricOptions options;
  options.max_lapse = 0.06;
  // 38/40 correct in Clear: lambda = 0.05, inside the bound.
  const PsychometricFit fit = FitPsychometric(kLevels, options);
  ASSERT_TRUE(fit.usable) << fit.note;
  EXPECT_GT(fit.lapse, 0.0);
  EXPECT_LT(fit.lapse, 0.06);
  EXPECT_TRUE(fit.lapse_se.has_value());
  // 30/40 in Clear: the lapse wants 0.25, stays at 0.06 and is held there for the intervals.
  std::vector<LevelCount> lapsing = kLevels;
  lapsing[0].correct = 30;
  const PsychometricFit bounded = FitPsychometric(lapsing, options);
  ASSERT_TRUE(bounded.usable) << bounded.note;
  EXPECT_DOUBLE_EQ(bounded.lapse, 0.06);
  EXPECT_TRUE(bounded.lapse_at_bound);
  EXPECT_FALSE(bounded.lapse_se.has_value());
  EXPECT_NE(bounded.note.find("bound"), std::string::npos);
  // Without a lapse, Clear is left out.
  EXPECT_EQ(FitPsychometric(kLevels, {}).trials, 160);
}

TEST(FitPsychometric, SaysWhyAFitIsUnusable) {
  EXPECT_EQ(FitPsychometric({{Snr(-6), 20, 10}}, {}).note,
            "fewer than two noise levels with trials");
  const PsychometricFit flat = FitPsychometric({{Snr(-12), 20, 20}, {Snr(-6), 20, 20}}, {});
  EXPECT_FALSE(flat.usable);
  const PsychometricFit step = FitPsychometric(
      {{Snr(-18), 20, 4}, {Snr(-12), 20, 4}, {Snr(-6), 20, 20}, {Snr(0), 20, 20}}, {});
  EXPECT_FALSE(step.usable);
  EXPECT_FALSE(step.note.empty());
  PsychometricOptions bad;
  bad.floor = 1.2;
  EXPECT_THROW(FitPsychometric(kLevels, bad), std::invalid_argument);
}

}  // namespace
}  // namespace avp::analysis

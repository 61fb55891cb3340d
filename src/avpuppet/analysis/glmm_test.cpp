#include "avpuppet/analysis/glmm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "avpuppet/analysis/testing/simulated_answers.h"
#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/video/ffprobe.h"

namespace avp::analysis {
namespace {

// lme4 called directly on answers.csv, the factors built as glmm.R documents them, with the
// random part our path reports: prints "term estimate se" per fixed effect.
std::string ReferenceR(const std::string& answers_csv, const std::string& random) {
  return "suppressPackageStartupMessages(library(lme4))\n"
         "d <- read.csv('" +
         answers_csv +
         "', colClasses = 'character')\n"
         "d <- d[d$block != 'practice', ]\n"
         "d$correct <- as.integer(d$correct)\n"
         "d$modality <- factor(d$modality, levels = intersect(c('HAO', 'HAV', 'AAO', 'AAV'), "
         "d$modality))\n"
         "d$snr <- ifelse(d$snr_db == '', 'clear', d$snr_db)\n"
         "db <- suppressWarnings(as.numeric(unique(d$snr)))\n"
         "d$snr <- factor(d$snr, levels = c(unique(d$snr)[is.na(db)], "
         "sort(db[!is.na(db)], decreasing = TRUE)))\n"
         "d$vowel <- factor(d$vowel)\n"
         "d$view <- as.integer(d$modality %in% c('HAV', 'AAV'))\n"
         "m <- suppressMessages(glmer(correct ~ modality * snr * vowel + " +
         random +
         ", data = d, family = binomial, control = glmerControl(optimizer = 'bobyqa', "
         "optCtrl = list(maxfun = 2e5))))\n"
         "co <- summary(m)$coefficients\n"
         "cat(sprintf('%s %.17g %.17g\\n', rownames(co), co[, 1], co[, 2]), sep = '')\n";
}

TEST(FitGlmm, FixedEffectsMatchLme4CalledDirectly) {
  testing::SimulatedExperiment e;
  e.snrs_db = {-16, -10, -4};
  e.clear = false;
  e.participants_per_group = 4;
  e.participant_spread_db = 3;
  e.slope_per_db = 0.25;
  e.lapse = 0.06;  // no cell all correct: no separation
  const avp::testing::TempDir dir;
  const std::string path = (dir / "answers.csv").string();
  std::ofstream(path) << testing::SimulatedAnswersCsv(e);
  const GlmmResult ours = FitGlmm(ReadAnswers(path), {});
  ASSERT_FALSE(ours.attempts.empty());
  // Items carry no variance of their own here, so the structures with items are singular and
  // participants' intercepts are what converges.
  EXPECT_TRUE(ours.converged);
  EXPECT_EQ(ours.attempts.back().status, "converged");
  ASSERT_FALSE(ours.random.empty());
  EXPECT_EQ(ours.random[0].group, "participant");
  EXPECT_GT(ours.random[0].sd_or_corr, 0.1);
  ASSERT_EQ(ours.fixed.size(), 24u);  // 4 modalities x 3 SNRs x 2 vowels
  EXPECT_EQ(ours.fixed[0].term, "(Intercept)");
  EXPECT_EQ(ours.observations, 8 * 2 * 2 * 3 * 5 * 2);
  const std::string random = ours.formula.substr(ours.formula.find(" + (") + 3);
  std::printf("model: %s (%s)\n", ours.formula.c_str(),
              ours.converged ? "converged" : "not converged");
  for (const GlmmAttempt& t : ours.attempts)
    std::printf("  tried %s: %s %s\n", t.random.c_str(), t.status.c_str(), t.message.c_str());
  std::ofstream(dir / "reference.R") << ReferenceR(path, random);
  const video::ProgramResult r = video::RunProgram({"Rscript", (dir / "reference.R").string()});
  ASSERT_EQ(r.status, 0) << r.last_error_line;
  std::map<std::string, std::pair<double, double>> reference;
  std::istringstream in(r.out);
  std::string term;
  double estimate, se;
  while (in >> term >> estimate >> se) reference[term] = {estimate, se};
  ASSERT_EQ(reference.size(), ours.fixed.size()) << r.out;
  double worst = 0;
  for (const FixedEffect& f : ours.fixed) {
    ASSERT_TRUE(reference.count(f.term)) << f.term;
    EXPECT_NEAR(f.estimate, reference[f.term].first, 1e-6) << f.term;
    EXPECT_NEAR(f.se, reference[f.term].second, 1e-6) << f.term;
    worst = std::max({worst, std::abs(f.estimate - reference[f.term].first),
                      std::abs(f.se - reference[f.term].second)});
    EXPECT_NEAR(f.odds_ratio, std::exp(f.estimate), 1e-12 * f.odds_ratio);
    EXPECT_LT(f.odds_ratio_low, f.odds_ratio);
    EXPECT_GT(f.odds_ratio_high, f.odds_ratio);
  }
  std::printf("largest |ours - lme4 direct| over estimates and SEs: %.3g\n", worst);
  // The AV modalities' advantage at the reference SNR shows as an odds ratio above 1.
  EXPECT_GT(ours.fixed[1].odds_ratio, 1.0);
}

TEST(FitGlmm, MissingRIsOneLineNamingTheInstall) {
  GlmmOptions options;
  options.rscript = "/nonexistent/Rscript";
  const std::string error = avp::testing::ErrorOf([&] { CheckGlmmAvailable(options); });
  EXPECT_NE(error.find("R is not installed"), std::string::npos) << error;
  EXPECT_NE(error.find("r-cran-lme4"), std::string::npos) << error;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  EXPECT_NO_THROW(CheckGlmmAvailable({}));
}

TEST(GlmmTrialsCsv, OneRowPerTestTrial) {
  testing::SimulatedExperiment e;
  e.participants_per_group = 1;
  const avp::testing::TempDir dir;
  std::ofstream(dir / "answers.csv") << testing::SimulatedAnswersCsv(e);
  const AnswerSet answers = ReadAnswers(dir / "answers.csv");
  const std::string csv = GlmmTrialsCsv(answers);
  EXPECT_EQ(std::size_t(std::count(csv.begin(), csv.end(), '\n')), answers.answers.size() + 1);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "participant,item,modality,snr,vowel,correct");
  EXPECT_NE(csv.find(",HAO,clear,a,"), std::string::npos);
}

}  // namespace
}  // namespace avp::analysis

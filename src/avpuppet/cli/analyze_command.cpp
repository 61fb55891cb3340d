// avpuppet analyze: the identification experiment's answers -> a report folder (scores,
// confusion matrices, relative visual contribution, repeated-measures ANOVA per group,
// psychometric functions and the audiovisual benefit; with --glmm, lme4's mixed model).
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

#include "avpuppet/analysis/analysis.h"
#include "avpuppet/analysis/report.h"
#include "avpuppet/cli/commands.h"

namespace avp::cli {
namespace {

struct AnalyzeFlags {
  std::string answers;
  std::string output;
  bool allow_unequal_trials = false;
  bool glmm = false;
  std::string rscript = "Rscript";
  double max_lapse = 0.0;  // 0: no lapse rate
  double confidence = 0.95;
  int bootstrap = analysis::AnalysisOptions{}.bootstrap;
};

int RunAnalyze(const AnalyzeFlags& f) {
  analysis::CheckReportFolder(f.output);  // before the work, not after
  analysis::GlmmOptions glmm;
  glmm.rscript = f.rscript;
  glmm.confidence = f.confidence;
  if (f.glmm) analysis::CheckGlmmAvailable(glmm);
  analysis::AnalysisOptions options;
  options.allow_unequal_trials = f.allow_unequal_trials;
  if (f.max_lapse > 0) options.max_lapse = f.max_lapse;
  options.confidence = f.confidence;
  options.bootstrap = f.bootstrap;
  analysis::Analysis a = analysis::Analyse(analysis::ReadAnswers(f.answers), options);
  if (f.glmm) {
    if (::isatty(STDERR_FILENO))  // the one step that can take minutes
      std::fprintf(stderr,
                   "fitting the logistic mixed model with lme4 (one glmer fit per random "
                   "structure tried; minutes on a large experiment)...\n");
    a.glmm = analysis::FitGlmm(a.answers, glmm);
  }
  analysis::WriteReport(a, f.output);
  std::printf("%swrote %s (report.md, tables as CSV, figures as SVG)\n",
              analysis::FormatSummary(a).c_str(), f.output.c_str());
  return 0;
}

}  // namespace

Command RegisterAnalyze(CLI::App& app) {
  auto f = std::make_shared<AnalyzeFlags>();
  CLI::App* c = app.add_subcommand(
      "analyze",
      "Analyse an identification experiment's answers.csv: scores, confusion matrices, C_RV, "
      "repeated-measures ANOVA, psychometric functions (SRT, slope) and the audiovisual "
      "benefit, and with --glmm a logistic mixed model; writes a report folder");
  c->add_option("answers", f->answers, "answers.csv (from 'avpuppet experiment export')")
      ->required();
  c->add_option("-o,--output", f->output, "Report folder to create (must be new or empty)")
      ->required();
  c->add_flag("--allow-unequal-trials", f->allow_unequal_trials,
              "Run the ANOVA even where cells hold different numbers of trials (each cell's "
              "score weighs the same); missing cells still stop it");
  c->add_flag("--glmm", f->glmm,
              "Also fit a logistic mixed model of trial correctness (modality x SNR x vowel, "
              "random intercepts for participant and item, random slopes where they converge) "
              "with R's lme4 through Rscript; needs R and lme4 (Debian r-cran-lme4)");
  c->add_option("--rscript", f->rscript, "The Rscript program for --glmm (found on PATH)")
      ->capture_default_str();
  c->add_option("--lapse", f->max_lapse,
                "Fit a lapse rate in [0, MAX] in the psychometric functions (e.g. 0.06; the Clear "
                "trials inform it); 0: none, the ceiling is 100%")
      ->check(CLI::Range(0.0, 0.5))
      ->capture_default_str();
  c->add_option("--confidence", f->confidence,
                "Level of the intervals (psychometric fits, AV benefit, odds ratios)")
      ->check(CLI::Range(0.5, 0.999))
      ->capture_default_str();
  c->add_option("--bootstrap", f->bootstrap,
                "Parametric bootstrap samples for the psychometric fits' percentile intervals "
                "(0: Wald intervals only)")
      ->check(CLI::IsMember({0}) | CLI::Range(100, 100000))
      ->capture_default_str();
  return [f] { return RunAnalyze(*f); };
}

}  // namespace avp::cli

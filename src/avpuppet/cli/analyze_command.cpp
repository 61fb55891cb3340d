// avpuppet analyze: the identification experiment's answers -> a report folder (scores,
// confusion matrices, relative visual contribution, repeated-measures ANOVA per group).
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
};

int RunAnalyze(const AnalyzeFlags& f) {
  analysis::CheckReportFolder(f.output);  // before the work, not after
  analysis::AnalysisOptions options;
  options.allow_unequal_trials = f.allow_unequal_trials;
  const analysis::Analysis a = analysis::Analyse(analysis::ReadAnswers(f.answers), options);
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
      "repeated-measures ANOVA; writes a report folder");
  c->add_option("answers", f->answers, "answers.csv (from 'avpuppet experiment export')")
      ->required();
  c->add_option("-o,--output", f->output, "Report folder to create (must be new or empty)")
      ->required();
  c->add_flag("--allow-unequal-trials", f->allow_unequal_trials,
              "Run the ANOVA even where cells hold different numbers of trials (each cell's "
              "score weighs the same); missing cells still stop it");
  return [f] { return RunAnalyze(*f); };
}

}  // namespace avp::cli

#include "avpuppet/analysis/glmm.h"

#include <stdlib.h>

#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "avpuppet/core/atomic_file.h"
#include "avpuppet/core/temporaries.h"
#include "avpuppet/io/csv_reader.h"
#include "avpuppet/video/ffprobe.h"

namespace avp::analysis {
namespace {

namespace fs = std::filesystem;

constexpr const char* kInstall = "Debian: r-cran-lme4; scripts/setup installs it";

// A folder of its own under the system's temporary folder, removed with everything in it (and on
// a signal that ends the process: temporaries.h).
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "avpuppet-glmm-XXXXXX").string();
    if (!::mkdtemp(pattern.data()))
      throw std::runtime_error("analyze --glmm: cannot create a temporary folder in " +
                               fs::temp_directory_path().string());
    path_ = pattern;
    RegisterTemporary(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
    UnregisterTemporary(path_);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

video::ProgramResult RunR(const GlmmOptions& options, const std::vector<std::string>& args) {
  std::vector<std::string> command = {options.rscript};
  command.insert(command.end(), args.begin(), args.end());
  try {
    return video::RunProgram(command);
  } catch (const std::runtime_error&) {
    throw std::runtime_error("analyze --glmm: cannot run " + options.rscript +
                             ": R is not installed (" + kInstall + ")");
  }
}

std::vector<std::string> SplitTabs(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t tab = line.find('\t', start);
    out.push_back(line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
    if (tab == std::string::npos) return out;
    start = tab + 1;
  }
}

double ParseNumber(const std::string& text, const fs::path& file) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty())
    throw std::runtime_error(file.string() + ": bad number '" + text + "' from glmm.R");
  return v;
}

void ReadFixed(const fs::path& path, double confidence, GlmmResult* result) {
  io::CsvReader csv(path);
  const std::size_t term = csv.Column("term"), estimate = csv.Column("estimate"),
                    se = csv.Column("se"), z = csv.Column("z"), p = csv.Column("p");
  const double q = boost::math::quantile(boost::math::normal(), 0.5 + confidence / 2);
  while (csv.Next()) {
    FixedEffect e;
    e.term = std::string(csv.Cell(term));
    e.estimate = csv.Number(estimate);
    e.se = csv.Number(se);
    e.z = csv.Number(z);
    e.p = csv.Number(p);
    e.odds_ratio = std::exp(e.estimate);
    e.odds_ratio_low = std::exp(e.estimate - q * e.se);
    e.odds_ratio_high = std::exp(e.estimate + q * e.se);
    result->fixed.push_back(e);
  }
}

void ReadInfo(const fs::path& path, GlmmResult* result) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": glmm.R wrote no results");
  std::string line;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = SplitTabs(line);
    const std::string& key = f[0];
    const auto field = [&](std::size_t i) { return i < f.size() ? f[i] : std::string(); };
    if (key == "lme4_version") result->lme4_version = field(1);
    if (key == "r_version") result->r_version = field(1);
    if (key == "formula") result->formula = field(1);
    if (key == "converged") result->converged = field(1) == "1";
    if (key == "observations") result->observations = int(ParseNumber(field(1), path));
    if (key == "log_likelihood") result->log_likelihood = ParseNumber(field(1), path);
    if (key == "aic") result->aic = ParseNumber(field(1), path);
    if (key == "attempt") result->attempts.push_back({field(1), field(2), field(3)});
    if (key == "warning") result->warnings.push_back(field(1));
    if (key == "random")
      result->random.push_back(
          {field(1), field(2), field(3), ParseNumber(field(4), path), ParseNumber(field(5), path)});
  }
}

}  // namespace

std::string GlmmTrialsCsv(const AnswerSet& answers) {
  std::string csv = "participant,item,modality,snr,vowel,correct\n";
  // Cells are written as answers.csv had them; a comma or quote would need quoting in R's
  // reader, so those are refused by name.
  const auto cell = [](const std::string& s, const char* column) {
    if (s.find_first_of(",\"\n") != std::string::npos)
      throw std::runtime_error("analyze --glmm: the " + std::string(column) + " '" + s +
                               "' has a comma or quote");
    return s;
  };
  for (const Answer& a : answers.answers)
    csv += cell(a.participant, "participant") + "," + cell(a.item, "item") + "," +
           std::string(ModalityName(a.modality)) + "," + SnrName(a.snr) + "," +
           cell(a.vowel, "vowel") + "," + (a.correct ? "1" : "0") + "\n";
  return csv;
}

void CheckGlmmAvailable(const GlmmOptions& options) {
  const video::ProgramResult r = RunR(
      options, {"-e", "quit(status = if (requireNamespace('lme4', quietly = TRUE)) 0 else 3)"});
  if (r.status == 3)
    throw std::runtime_error("analyze --glmm: R has no lme4 package (" + std::string(kInstall) +
                             ")");
  if (r.status != 0)
    throw std::runtime_error("analyze --glmm: " + options.rscript + " failed (" +
                             r.last_error_line + ")");
}

GlmmResult FitGlmm(const AnswerSet& answers, const GlmmOptions& options) {
  GlmmResult result;
  result.trials_csv = GlmmTrialsCsv(answers);
  const ScratchFolder scratch;
  WriteFileAtomically(scratch.path() / "trials.csv", result.trials_csv);
  WriteFileAtomically(scratch.path() / "glmm.R", GlmmScript());
  const video::ProgramResult r =
      RunR(options, {(scratch.path() / "glmm.R").string(), (scratch.path() / "trials.csv").string(),
                     scratch.path().string()});
  if (r.status == 3)
    throw std::runtime_error("analyze --glmm: R has no lme4 package (" + std::string(kInstall) +
                             ")");
  if (r.status != 0) throw std::runtime_error("analyze --glmm: " + r.last_error_line);
  ReadFixed(scratch.path() / "fixed.csv", options.confidence, &result);
  ReadInfo(scratch.path() / "info.tsv", &result);
  return result;
}

}  // namespace avp::analysis

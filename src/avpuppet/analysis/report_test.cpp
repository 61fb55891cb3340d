#include "avpuppet/analysis/report.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::analysis {
namespace {

namespace fs = std::filesystem;

// Both groups, 3 participants each, 2 vowels, Clear and -6 dB, 5 consonants x 2 trials per
// cell; one time-out; responses drawn so AV beats AO.
AnswerSet SmallExperiment(const testing::TempDir& dir) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  const char* consonants[] = {"b", "d", "g", "v", "z"};
  std::string csv =
      "participant,group,block,trial,vowel,consonant,item,modality,snr_db,response,correct,"
      "rt_ms\n";
  for (const char* group : {"human", "avatar"})
    for (int p = 0; p < 3; ++p) {
      const std::string who = std::string(group).substr(0, 1) + std::to_string(p);
      csv += who + "," + group + ",practice,1,a,b,aba_1,HAV,,b,1,700\n";
      int trial = 0;
      for (const char* vowel : {"a", "i"})
        for (const char* modality :
             {group[0] == 'h' ? "HAO" : "AAO", group[0] == 'h' ? "HAV" : "AAV"})
          for (const char* snr : {"", "-6"})
            for (int c = 0; c < 5; ++c)
              for (int rep = 0; rep < 2; ++rep) {
                const double p_right = snr[0] ? (modality[2] == 'V' ? 0.8 : 0.5) : 0.97;
                const int r = u(rng) < p_right ? c : int(u(rng) * 5) % 5;
                const bool timeout = who == "a1" && trial == 7;
                csv += who + "," + group + ",1," + std::to_string(++trial) + "," + vowel + "," +
                       consonants[c] + ",x," + modality + "," + snr + "," +
                       (timeout ? "" : consonants[r]) + "," + (!timeout && r == c ? "1" : "0") +
                       "," + (timeout ? "" : "850") + "\n";
              }
    }
  std::ofstream(dir / "answers.csv") << csv;
  return ReadAnswers(dir / "answers.csv");
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(WriteReport, WritesEveryTableAndFigureAndNothingElse) {
  testing::TempDir dir;
  const Analysis a = Analyse(SmallExperiment(dir), {});
  EXPECT_EQ(a.answers.practice_rows, 6);
  EXPECT_EQ(a.answers.timeouts, 1);
  WriteReport(a, dir / "report");
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "report"))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{
                       "anova.csv", "av_benefit.csv", "av_benefit_summary.csv", "confusion.csv",
                       "confusion_AAO.svg", "confusion_AAV.svg", "confusion_HAO.svg",
                       "confusion_HAV.svg", "psychometric.csv", "psychometric.svg", "report.md",
                       "scores_by_snr.svg", "scores_modality.csv", "scores_modality_snr.csv",
                       "scores_modality_vowel.csv", "scores_modality_vowel_snr.csv",
                       "scores_participants.csv", "visual_contribution.csv"}));
  for (const auto& e : fs::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find("partial"), std::string::npos);

  const std::string md = Slurp(dir / "report" / "report.md");
  EXPECT_NE(md.find("6 practice rows ignored; 1 time-outs"), std::string::npos);
  EXPECT_NE(md.find("### Group avatar"), std::string::npos);
  EXPECT_NE(md.find("| modality:vowel:noise |"), std::string::npos);
  // Clear is near perfect but not perfect in this data, so C_RV is defined or says why.
  const std::string crv = Slurp(dir / "report" / "visual_contribution.csv");
  EXPECT_EQ(crv.substr(0, crv.find('\n')), "snr_db,c_n,c_s,c_a,c_rv,note");

  // The confusion rows count answers; the time-out is in its own column.
  const std::string confusion = Slurp(dir / "report" / "confusion.csv");
  int timeouts = 0;
  std::istringstream lines(confusion);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "modality,vowel,presented,b,d,g,v,z,timeouts,trials,score");
  int trials = 0;
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::istringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 11u) << line;
    int answered = 0;
    for (int j = 3; j < 8; ++j) answered += std::stoi(cells[std::size_t(j)]);
    EXPECT_EQ(answered + std::stoi(cells[8]), std::stoi(cells[9])) << line;
    timeouts += std::stoi(cells[8]);
    trials += std::stoi(cells[9]);
  }
  EXPECT_EQ(timeouts, 1);
  EXPECT_EQ(trials, 2 * 3 * 2 * 2 * 2 * 5 * 2);

  // The figure: one line per modality, the dashed chance line at 20 %, a legend.
  const std::string svg = ScoreBySnrSvg(a);
  EXPECT_NE(svg.find("stroke-dasharray=\"6 4\""), std::string::npos);
  EXPECT_NE(svg.find("chance (20%)"), std::string::npos);
  for (const char* m : {"HAO", "HAV", "AAO", "AAV"})
    EXPECT_NE(svg.find(">" + std::string(m) + "<"), std::string::npos) << m;
  EXPECT_NE(svg.find(">Clear<"), std::string::npos);
  EXPECT_NE(svg.find(">-6 dB<"), std::string::npos);
}

// Every unrotated text of a figure, its width estimated generously (0.6 em a character, 0.65
// in bold), lies inside the viewBox: no clipped titles or labels.
void ExpectTextsInside(const std::string& svg, const std::string& name) {
  const auto attr = [](const std::string& tag, const std::string& key) -> std::string {
    const std::size_t at = tag.find(" " + key + "=\"");
    if (at == std::string::npos) return "";
    const std::size_t start = at + key.size() + 3;
    return tag.substr(start, tag.find('"', start) - start);
  };
  const std::string head = svg.substr(0, svg.find('>'));
  const double width = std::stod(attr(head, "width")), height = std::stod(attr(head, "height"));
  double font = std::stod(attr(head, "font-size"));
  int texts = 0;
  for (std::size_t at = svg.find("<text"); at != std::string::npos;
       at = svg.find("<text", at + 1)) {
    const std::size_t close = svg.find('>', at);
    const std::string tag = svg.substr(at, close - at);
    if (!attr(tag, "transform").empty()) continue;
    const std::string body = svg.substr(close + 1, svg.find("</text>", close) - close - 1);
    const double size = attr(tag, "font-size").empty() ? font : std::stod(attr(tag, "font-size"));
    const double w = double(body.size()) * size * (attr(tag, "font-weight") == "bold" ? 0.65 : 0.6);
    const double x = std::stod(attr(tag, "x")), y = std::stod(attr(tag, "y"));
    const std::string anchor = attr(tag, "text-anchor");
    const double left = anchor == "middle" ? x - w / 2 : anchor == "end" ? x - w : x;
    EXPECT_GE(left, 0.0) << name << ": " << body;
    EXPECT_LE(left + w, width) << name << ": " << body;
    EXPECT_GE(y - size, 0.0) << name << ": " << body;
    EXPECT_LE(y, height) << name << ": " << body;
    ++texts;
  }
  EXPECT_GT(texts, 5) << name;
}

TEST(Figures, EveryTextFitsItsFigure) {
  testing::TempDir dir;
  const Analysis a = Analyse(SmallExperiment(dir), {});
  ExpectTextsInside(ScoreBySnrSvg(a), "scores_by_snr");
  ExpectTextsInside(PsychometricSvg(a), "psychometric");
  for (Modality m : kAllModalities) ExpectTextsInside(ConfusionSvg(a, m), "confusion");
  // One vowel and three consonants: the narrowest confusion figure, whose title was clipped.
  AnswerSet narrow = a.answers;
  std::erase_if(narrow.answers, [](const Answer& x) {
    return x.vowel != "a" || (x.consonant != "b" && x.consonant != "d" && x.consonant != "g") ||
           (x.response != "b" && x.response != "d" && x.response != "g");
  });
  narrow.consonants = {"b", "d", "g"};
  const Analysis n = Analyse(narrow, {});
  ExpectTextsInside(ConfusionSvg(n, Modality::kHAO), "narrow confusion");
  ExpectTextsInside(PsychometricSvg(n), "narrow psychometric");
}

TEST(WriteReport, SaysWhatCrvMeansPerSnr) {
  testing::TempDir dir;
  const Analysis a = Analyse(SmallExperiment(dir), {});
  WriteReport(a, dir / "report");
  const std::string md = Slurp(dir / "report" / "report.md");
  EXPECT_NE(md.find("above 1 = it helps more"), std::string::npos);
  EXPECT_NE(md.find("| C_RV | what it says |"), std::string::npos);
  EXPECT_NE(md.find("## Psychometric functions"), std::string::npos);
  EXPECT_NE(md.find("SRT** (speech reception threshold)"), std::string::npos);
  EXPECT_NE(md.find("![Psychometric functions](psychometric.svg)"), std::string::npos);
}

TEST(WriteReport, RefusesAFolderInUseAndLeavesItAlone) {
  testing::TempDir dir;
  const Analysis a = Analyse(SmallExperiment(dir), {});
  fs::create_directories(dir / "used");
  std::ofstream(dir / "used" / "notes.txt") << "mine";
  EXPECT_NE(testing::ErrorOf([&] { WriteReport(a, dir / "used"); }).find("is not empty"),
            std::string::npos);
  EXPECT_EQ(Slurp(dir / "used" / "notes.txt"), "mine");
  fs::create_directories(dir / "empty");
  WriteReport(a, dir / "empty");  // an empty folder is fine
  EXPECT_TRUE(fs::exists(dir / "empty" / "report.md"));
}

}  // namespace
}  // namespace avp::analysis

#include "avpuppet/analysis/answers.h"

#include <gtest/gtest.h>

#include <fstream>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::analysis {
namespace {

constexpr const char* kHeader =
    "participant,group,block,trial,vowel,consonant,item,modality,snr_db,response,correct,rt_ms\n";

// A small valid file: a practice row, answers, a time-out, both groups.
std::string ValidRows() {
  return "p1,human,practice,1,a,b,aba_1,HAV,,b,1,900\n"  // line 2
         "p1,human,1,1,a,b,aba_1,HAV,,b,1,812\n"
         "p1,human,1,2,a,d,ada_1,HAO,-6,g,0,1450\n"
         "p1,human,1,3,a,g,aga_2,HAO,-12,,0,\n"  // time-out
         "p2,avatar,1,1,a,b,aba_1,AAV,-18,d,0,2000\n"
         "p2,avatar,1,2,a,d,ada_1,AAO,,d,1,0\n";
}

std::filesystem::path Write(const testing::TempDir& dir, const std::string& text) {
  const auto path = dir / "answers.csv";
  std::ofstream(path) << text;
  return path;
}

TEST(ReadAnswers, ReadsRowsSkipsPracticeCountsTimeouts) {
  testing::TempDir dir;
  const AnswerSet set = ReadAnswers(Write(dir, kHeader + ValidRows()));
  ASSERT_EQ(set.answers.size(), 5u);
  EXPECT_EQ(set.practice_rows, 1);
  EXPECT_EQ(set.timeouts, 1);
  EXPECT_EQ(set.consonants, (std::vector<std::string>{"b", "d", "g"}));
  const Answer& a = set.answers[1];
  EXPECT_EQ(a.line, 4u);
  EXPECT_EQ(a.modality, Modality::kHAO);
  ASSERT_TRUE(a.snr.db.has_value());
  EXPECT_EQ(*a.snr.db, -6.0);
  EXPECT_EQ(a.response, "g");
  EXPECT_FALSE(a.correct);
  EXPECT_EQ(a.rt_ms, 1450);
  EXPECT_TRUE(set.answers[2].timed_out());
  EXPECT_FALSE(set.answers[2].rt_ms.has_value());
  EXPECT_FALSE(set.answers[0].snr.db.has_value());  // Clear
  EXPECT_EQ(SnrLabel(set.answers[0].snr), "Clear");
  EXPECT_EQ(SnrLabel(set.answers[3].snr), "-18 dB");
}

TEST(ReadAnswers, AcceptsExtraColumnsInAnyOrder) {
  testing::TempDir dir;
  const AnswerSet set = ReadAnswers(
      Write(dir,
            "session,rt_ms,correct,response,snr_db,modality,item,consonant,vowel,trial,block,"
            "group,participant,browser\n"
            "s1,700,1,b,-6,AAV,aba_1,b,a,1,1,avatar,p9,chromium\n"));
  ASSERT_EQ(set.answers.size(), 1u);
  EXPECT_EQ(set.answers[0].participant, "p9");
  EXPECT_EQ(set.answers[0].rt_ms, 700);
}

TEST(SnrOrder, ClearFirstThenDecreasingSnr) {
  EXPECT_LT(Snr{}, Snr{-6.0});
  EXPECT_LT(Snr{-6.0}, Snr{-12.0});
  EXPECT_FALSE(Snr{-12.0} < Snr{-6.0});
  EXPECT_FALSE(Snr{} < Snr{});
}

// Replaces line `line` (1-based, header = 1) of the valid file and returns the error.
std::string ErrorWithLine(int line, const std::string& row) {
  testing::TempDir dir;
  std::string text = kHeader + ValidRows();
  std::size_t start = 0;
  for (int l = 1; l < line; ++l) start = text.find('\n', start) + 1;
  const std::size_t end = text.find('\n', start);
  text.replace(start, end - start, row);
  const auto path = Write(dir, text);
  return testing::ErrorOf([&] { ReadAnswers(path); });
}

TEST(ReadAnswers, RejectsEachKindOfMalformedRowWithItsLine) {
  struct Case {
    int line;
    std::string row;
    std::string message;
  };
  const std::vector<Case> cases = {
      {3, "p1,human,1,1,a,b,aba_1,HVA,,b,1,812", ":3: unknown modality 'HVA'"},
      {4, "p1,human,1,2,a,d,ada_1,HAO,-6,g,2,1450", ":4: bad correct '2'"},
      {4, "p1,human,1,2,a,d,ada_1,HAO,-6,g,yes,1450", ":4: bad correct 'yes'"},
      {4, "p1,human,1,2,a,d,ada_1,HAO,-6,g,1,1450", ":4: correct is 1 but the response 'g' is not"},
      {3, "p1,human,1,1,a,b,aba_1,HAV,,b,0,812", ":3: correct is 0 but the response 'b' is the"},
      {5, "p1,human,1,3,a,g,aga_2,HAO,-12,,1,", ":5: correct is 1 for a time-out"},
      {3, "p1,human,1,1,a,b,aba_1,HAV,,b,1,-5", ":3: bad rt_ms '-5'"},
      {3, "p1,human,1,1,a,b,aba_1,HAV,,b,1,81.2", ":3: bad rt_ms '81.2'"},
      {3, "p1,human,1,1,a,b,aba_1,HAV,,b,1,", ":3: empty rt_ms for an answer"},
      {5, "p1,human,1,3,a,g,aga_2,HAO,-12,,0,4000", ":5: rt_ms '4000' for a time-out"},
      {3, "p1,human,0,1,a,b,aba_1,HAV,,b,1,812", ":3: bad block '0'"},
      {3, "p1,human,one,1,a,b,aba_1,HAV,,b,1,812", ":3: bad block 'one'"},
      {3, "p1,human,1,x,a,b,aba_1,HAV,,b,1,812", ":3: bad trial 'x'"},
      {3, "p1,human,1,1,a,b,aba_1,HAV,loud,b,1,812", ":3: bad value 'loud' in column 'snr_db'"},
      {3, ",human,1,1,a,b,aba_1,HAV,,b,1,812", ":3: empty participant"},
      {3, "p1,human,1,1,,b,aba_1,HAV,,b,1,812", ":3: empty vowel"},
      {3, "p1,human,1,1,a,b,aba_1,HAV,,b,1", ":3: expected 12 cells, found 11"},
      {6, "p1,avatar,1,1,a,b,aba_1,AAV,-18,d,0,2000", ":6: participant 'p1' in group 'avatar'"},
      {4, "p1,human,1,1,a,d,ada_1,HAO,-6,g,0,1450", ":4: participant 'p1' block 1 trial 1 again"},
      {4, "p1,human,1,2,a,d,ada_1,HAO,-6,x,0,1450", ":4: response 'x' is none of the consonants"},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorWithLine(c.line, c.row);
    EXPECT_NE(error.find("answers.csv" + c.message), std::string::npos)
        << "row '" << c.row << "' gave: '" << error << "'";
  }
}

TEST(ReadAnswers, RejectsMissingColumnsAndFilesWithoutTrials) {
  testing::TempDir dir;
  const auto no_rt = Write(dir,
                           "participant,group,block,trial,vowel,consonant,item,modality,"
                           "snr_db,response,correct\np1,human,1,1,a,b,x,HAV,,b,1\n");
  EXPECT_NE(
      testing::ErrorOf([&] { ReadAnswers(no_rt); }).find("answers.csv:1: missing column 'rt_ms'"),
      std::string::npos);
  const auto practice_only =
      Write(dir, std::string(kHeader) + "p1,human,practice,1,a,b,x,HAV,,b,1,5\n");
  EXPECT_NE(testing::ErrorOf([&] { ReadAnswers(practice_only); }).find("no test rows (1 practice"),
            std::string::npos);
}

}  // namespace
}  // namespace avp::analysis

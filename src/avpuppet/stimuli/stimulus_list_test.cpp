#include "avpuppet/stimuli/stimulus_list.h"
#include "avpuppet/core/conditions.h"

#include <gtest/gtest.h>

#include <fstream>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::stimuli {
namespace {

using avp::testing::ErrorOf;

std::filesystem::path Write(const avp::testing::TempDir& dir, const std::string& text) {
  const auto path = dir / "list.csv";
  std::ofstream(path) << text;
  return path;
}

TEST(RecordingList, ReadsRowsAndResolvesPaths) {
  avp::testing::TempDir dir;
  const auto list = Write(dir,
                          "video,consonant,vowel,item,speaker\n"
                          "clips/aba.mp4,b,a,aba_1,s1\n"
                          "/abs/iki.mp4,k,i,iki_1,\n");
  const std::vector<Recording> r = ReadRecordingList(list);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].video, dir.path() / "clips/aba.mp4");
  EXPECT_EQ(r[0].line, 2);
  EXPECT_EQ(r[0].consonant, "b");
  EXPECT_EQ(r[0].speaker, "s1");
  EXPECT_EQ(r[1].video, "/abs/iki.mp4");
  EXPECT_EQ(r[1].speaker, "");
  EXPECT_EQ(r[1].Where(), list.string() + ":3");
  // speaker is optional
  EXPECT_EQ(ReadRecordingList(Write(dir, "item,video,vowel,consonant\nx,a.mp4,a,b\n")).size(), 1u);
}

TEST(RecordingList, BadRowsNameTheirLine) {
  avp::testing::TempDir dir;
  const auto bad = [&](const std::string& text) {
    return ErrorOf([&] { ReadRecordingList(Write(dir, text)); });
  };
  EXPECT_NE(bad("video,consonant,vowel\na.mp4,b,a\n").find("missing column 'item'"),
            std::string::npos);
  EXPECT_NE(bad("video,consonant,vowel,item\na.mp4,b,a,x\nb.mp4,,a,y\n").find("list.csv:3"),
            std::string::npos);
  EXPECT_NE(bad("video,consonant,vowel,item\na.mp4,b,a,x\nb.mp4,d,a,x\n")
                .find(":3: item 'x' "
                      "appears twice"),
            std::string::npos);
  EXPECT_NE(bad("video,consonant,vowel,item\na.mp4,b,a,x/y\n").find("list.csv:2"),
            std::string::npos);
  EXPECT_NE(bad("video,consonant,vowel,item\n").find("no recordings"), std::string::npos);
}

TEST(SnrList, ParsesClearAndNumbers) {
  const std::vector<Snr> s = ParseSnrList("clear,-6,-12, -18");
  ASSERT_EQ(s.size(), 4u);
  EXPECT_FALSE(s[0]);
  EXPECT_EQ(*s[3], -18.0);
  EXPECT_EQ(SnrName(s[0]), "clear");
  EXPECT_EQ(SnrName(s[2]), "-12");
  EXPECT_EQ(SnrName(-4.5), "-4.5");
  EXPECT_THROW(ParseSnrList("clear,-6dB"), std::invalid_argument);
  EXPECT_THROW(ParseSnrList("-6,-6"), std::invalid_argument);
  EXPECT_THROW(ParseSnrList(""), std::invalid_argument);
}

}  // namespace
}  // namespace avp::stimuli

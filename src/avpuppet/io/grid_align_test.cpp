#include "avpuppet/io/grid_align.h"

#include <gtest/gtest.h>

#include <fstream>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"

namespace avp::io {
namespace {

using avp::testing::ErrorOf;
using avp::testing::TempDir;

TEST(GridAlign, ReadsWordsInSeconds) {
  TempDir dir;
  std::ofstream(dir / "a.align") << "0 23750 sil\n23750 29500 bin\n29500 34000 blue\n\n";
  const std::vector<AlignedWord> words = ReadGridAlign(dir / "a.align");
  ASSERT_EQ(words.size(), 3u);
  EXPECT_EQ(words[1].word, "bin");
  EXPECT_DOUBLE_EQ(words[1].start_s, 0.95);
  EXPECT_DOUBLE_EQ(words[1].end_s, 1.18);
}

TEST(GridAlign, BadFilesNameTheLine) {
  TempDir dir;
  const auto error_for = [&](const std::string& text) {
    std::ofstream(dir / "b.align") << text;
    return ErrorOf([&] { ReadGridAlign(dir / "b.align"); });
  };
  EXPECT_NE(error_for("").find("empty alignment"), std::string::npos);
  EXPECT_NE(error_for("0 100 sil\n100 bin\n").find("b.align:2: expected 'start end word'"),
            std::string::npos);
  EXPECT_NE(error_for("0 100 sil\n200 150 bin\n").find(":2:"), std::string::npos);
  EXPECT_NE(error_for("0 100 sil\n50 150 bin\n").find("before the previous one ends"),
            std::string::npos);
  EXPECT_NE(error_for("0 x sil\n").find(":1:"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadGridAlign(dir / "missing.align"); }).find("missing.align"),
            std::string::npos);
}

}  // namespace
}  // namespace avp::io

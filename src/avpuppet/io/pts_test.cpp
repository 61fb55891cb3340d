#include "avpuppet/io/pts.h"

#include <gtest/gtest.h>

#include <iterator>

#include <stdexcept>
#include <string>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/io/test_util.h"

namespace avp::io {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

Shape68 ExampleShape() {
  Shape68 shape;
  for (int i = 0; i < kLandmarkCount; ++i) {
    shape[i] = {100.0 + 3.25 * i + 1.0 / (i + 3), 50.0 - 0.5 * i + 1.0 / (i + 7)};
  }
  shape[0] = {-0.75, 0.0};  // a point left of the image: the +1 / -1 must not clamp
  return shape;
}

using avp::testing::ErrorOf;

std::string PtsText(int n, const std::string& points) {
  return "version: 1\nn_points: " + std::to_string(n) + "\n{\n" + points + "}\n";
}

TEST(Pts, ReadSubtractsOneFromEveryCoordinate) {
  TempDir dir;
  WriteText(dir / "a.pts", PtsText(2, "1 1\n10.5 20.25\n"));
  const std::vector<Point2> points = ReadPtsPoints(dir / "a.pts");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0], (Point2{0.0, 0.0}));
  EXPECT_EQ(points[1], (Point2{9.5, 19.25}));
}

TEST(Pts, WriteAddsOneAndUsesTheIbugHeader) {
  TempDir dir;
  Shape68 shape;
  shape[0] = {0.0, 0.0};
  shape[67] = {9.5, 19.25};
  WritePts(dir / "a.pts", shape);
  const std::string text = ReadText(dir / "a.pts");
  EXPECT_EQ(text.rfind("version: 1\nn_points: 68\n{\n1.000000 1.000000\n", 0), 0u) << text;
  EXPECT_NE(text.find("\n10.500000 20.250000\n}\n"), std::string::npos) << text;
}

TEST(Pts, RoundTripIsExactToTheSixPrintedDecimals) {
  TempDir dir;
  const Shape68 shape = ExampleShape();
  WritePts(dir / "a.pts", shape);
  const Shape68 back = ReadPts(dir / "a.pts");
  for (int i = 0; i < kLandmarkCount; ++i) {
    EXPECT_NEAR(back[i].x, shape[i].x, 5e-7 + 1e-12) << i;
    EXPECT_NEAR(back[i].y, shape[i].y, 5e-7 + 1e-12) << i;
  }
  // Writing what was read reproduces the file byte for byte.
  WritePts(dir / "b.pts", back);
  EXPECT_EQ(ReadText(dir / "a.pts"), ReadText(dir / "b.pts"));
}

TEST(Pts, WriteLeavesNoTemporaryAndReplacesAnExistingFile) {
  TempDir dir;
  WriteText(dir / "a.pts", "old content");
  WritePts(dir / "a.pts", ExampleShape());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
  EXPECT_NEAR(ReadPts(dir / "a.pts")[5].x, ExampleShape()[5].x, 1e-6);
  EXPECT_NE(ReadText(dir / "a.pts"), "old content");
}

TEST(Pts, WriteToAMissingFolderThrowsNamingTheFile) {
  TempDir dir;
  const std::string message = ErrorOf([&] { WritePts(dir / "no" / "a.pts", Shape68{}); });
  EXPECT_NE(message.find("a.pts"), std::string::npos) << message;
}

TEST(Pts, AcceptsCrlfExtraSpacesAndBlankLines) {
  TempDir dir;
  WriteText(dir / "a.pts", "version: 1\r\nn_points:  2\r\n{\r\n  3.5\t4.5 \r\n\r\n5 6\r\n}\r\n");
  const std::vector<Point2> points = ReadPtsPoints(dir / "a.pts");
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0], (Point2{2.5, 3.5}));
  EXPECT_EQ(points[1], (Point2{4.0, 5.0}));
}

TEST(Pts, ReadPtsRejectsAFileWithoutSixtyEightPoints) {
  TempDir dir;
  WriteText(dir / "three.pts", PtsText(3, "1 1\n2 2\n3 3\n"));
  EXPECT_EQ(ReadPtsPoints(dir / "three.pts").size(), 3u);
  const std::string message = ErrorOf([&] { ReadPts(dir / "three.pts"); });
  EXPECT_NE(message.find("three.pts"), std::string::npos) << message;
  EXPECT_NE(message.find("68"), std::string::npos) << message;
}

struct MalformedCase {
  const char* name;
  std::string text;
  const char* expected;  // a fragment the message must hold besides the file name
};

TEST(Pts, MalformedFilesThrowNamingTheFileAndLine) {
  const MalformedCase cases[] = {
      {"not_a_number", PtsText(2, "1 1\n1,5 2\n"), "bad.pts:5:"},
      {"one_value", PtsText(2, "1 1\n2\n"), "bad.pts:5:"},
      {"three_values", PtsText(2, "1 1\n2 3 4\n"), "bad.pts:5:"},
      {"trailing_junk", PtsText(2, "1 1\n2 3x\n"), "bad.pts:5:"},
      {"count_mismatch", PtsText(3, "1 1\n2 2\n"), "lists 2"},
      {"no_closing_brace", "version: 1\nn_points: 1\n{\n1 1\n", "'}'"},
      {"no_n_points", "version: 1\n{\n1 1\n}\n", "n_points"},
      {"bad_n_points", "version: 1\nn_points: many\n{\n}\n", "bad.pts:2:"},
      // A count no file of this size can hold is refused, not allocated.
      {"huge_n_points", "version: 1\nn_points: 99999999999\n{\n1 2\n}\n",
       "bad.pts:3: n_points is 99999999999 but the file has only"},
      {"nan", PtsText(2, "1 1\nnan 2\n"), "bad.pts:5: point 'nan 2' is not an image position"},
      {"inf", PtsText(2, "inf 1\n1 2\n"), "bad.pts:4:"},
      {"absurd", PtsText(2, "1 1\n1e300 2\n"), "bad.pts:5:"},
      {"not_pts", "hello world\n", "bad.pts:1:"},
      {"empty", "", "bad.pts"},
  };
  TempDir dir;
  for (const MalformedCase& c : cases) {
    WriteText(dir / "bad.pts", c.text);
    const std::string message = ErrorOf([&] { ReadPtsPoints(dir / "bad.pts"); });
    EXPECT_NE(message.find("bad.pts"), std::string::npos) << c.name << ": '" << message << "'";
    EXPECT_NE(message.find(c.expected), std::string::npos) << c.name << ": '" << message << "'";
  }
}

TEST(Pts, MissingFileThrowsNamingIt) {
  TempDir dir;
  const std::string message = ErrorOf([&] { ReadPts(dir / "absent.pts"); });
  EXPECT_NE(message.find("absent.pts"), std::string::npos) << message;
  const std::string folder = ErrorOf([&] { ReadPts(dir.path()); });
  EXPECT_NE(folder.find(dir.path().string()), std::string::npos) << folder;
}

}  // namespace
}  // namespace avp::io

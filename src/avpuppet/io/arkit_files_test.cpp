#include "avpuppet/io/arkit_files.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/io/csv_reader.h"

namespace avp::io {
namespace {

using avp::testing::TempDir;

// A state whose every value differs from the others, so that a column in the wrong place shows.
FaceState Distinct(int frame) {
  FaceState s;
  for (int i = 0; i < kBlendshapeCount; ++i)
    s.blendshapes[static_cast<std::size_t>(i)] = (i + 1) / 100.0 + frame / 1000.0;
  s.head = {0.1, -0.2, 0.03, 1.5, -2.5, 4.0};
  s.left_eye = {0.05, -0.06};
  s.right_eye = {0.07, 0.08};
  s.tongue = {0.5, -1.0, 1.5, -2.0, 2.5};
  return s;
}

TEST(LiveLinkFaceOrder, HasEveryBlendshapeOnce) {
  std::set<Blendshape> seen(kLiveLinkFaceOrder.begin(), kLiveLinkFaceOrder.end());
  EXPECT_EQ(seen.size(), std::size_t(kBlendshapeCount));
  EXPECT_EQ(kLiveLinkFaceOrder.front(), Blendshape::kEyeBlinkLeft);
  EXPECT_EQ(kLiveLinkFaceOrder[7], Blendshape::kEyeBlinkRight);
  EXPECT_EQ(kLiveLinkFaceOrder[17], Blendshape::kJawOpen);
  EXPECT_EQ(kLiveLinkFaceOrder.back(), Blendshape::kTongueOut);
}

TEST(LiveLinkTimecode, FramesWithinTheSecond) {
  EXPECT_EQ(LiveLinkTimecode(0.0, 25), "00:00:00:00.000");
  EXPECT_EQ(LiveLinkTimecode(0.04, 25), "00:00:00:01.000");
  EXPECT_EQ(LiveLinkTimecode(1.0, 25), "00:00:01:00.000");
  EXPECT_EQ(LiveLinkTimecode(2.98, 25), "00:00:02:24.500");
  EXPECT_EQ(LiveLinkTimecode(3723.0 + 0.5, 30), "01:02:03:15.000");
  EXPECT_EQ(LiveLinkTimecode(1.0, 29.97), "00:00:00:29.970");
  EXPECT_THROW(LiveLinkTimecode(0.0, 0.0), std::invalid_argument);
}

TEST(LiveLinkFaceCsvWriter, ReadsBackInLiveLinkFacesLayout) {
  TempDir dir;
  const auto path = dir / "take.csv";
  {
    LiveLinkFaceCsvWriter writer(path, 25.0);
    for (int i = 0; i < 3; ++i) writer.Write(i / 25.0, Distinct(i));
    EXPECT_FALSE(std::filesystem::exists(path));  // not before Commit
    writer.Commit();
  }
  CsvReader csv(path);
  const auto& header = csv.header();
  ASSERT_EQ(header.size(), 2u + kBlendshapeCount + 9u);
  EXPECT_EQ(header[0], "Timecode");
  EXPECT_EQ(header[1], "BlendShapeCount");
  EXPECT_EQ(header[2], "EyeBlinkLeft");
  EXPECT_EQ(header[3], "EyeLookDownLeft");
  EXPECT_EQ(header[16], "JawForward");
  EXPECT_EQ(header[17], "JawRight");
  EXPECT_EQ(header[18], "JawLeft");
  EXPECT_EQ(header[19], "JawOpen");
  EXPECT_EQ(header[53], "TongueOut");
  EXPECT_EQ(header[54], "HeadYaw");
  EXPECT_EQ(header[62], "RightEyeRoll");
  int rows = 0;
  while (csv.Next()) {
    const FaceState want = Distinct(rows);
    EXPECT_EQ(csv.Cell(0), LiveLinkTimecode(rows / 25.0, 25.0));
    EXPECT_EQ(csv.Integer(1), 61);
    for (std::size_t c = 0; c < kLiveLinkFaceOrder.size(); ++c) {
      const Blendshape b = kLiveLinkFaceOrder[c];
      EXPECT_EQ(header[2 + c], CapitalisedBlendshapeName(b));
      EXPECT_NEAR(csv.Number(2 + c), want[b], 1e-6) << header[2 + c];
    }
    EXPECT_NEAR(csv.Number(csv.Column("HeadYaw")), want.head.ry, 1e-6);
    EXPECT_NEAR(csv.Number(csv.Column("HeadPitch")), want.head.rx, 1e-6);
    EXPECT_NEAR(csv.Number(csv.Column("HeadRoll")), want.head.rz, 1e-6);
    EXPECT_NEAR(csv.Number(csv.Column("LeftEyeYaw")), want.left_eye.yaw, 1e-6);
    EXPECT_NEAR(csv.Number(csv.Column("RightEyePitch")), want.right_eye.pitch, 1e-6);
    EXPECT_EQ(csv.Number(csv.Column("LeftEyeRoll")), 0.0);
    ++rows;
  }
  EXPECT_EQ(rows, 3);
}

TEST(LiveLinkFaceCsvWriter, LeavesNothingWithoutCommit) {
  TempDir dir;
  {
    LiveLinkFaceCsvWriter writer(dir / "take.csv", 25.0);
    writer.Write(0.0, Distinct(0));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

TEST(FaceStateJsonlWriter, OneObjectPerFrameWithEveryValue) {
  TempDir dir;
  const auto path = dir / "take.jsonl";
  {
    FaceStateJsonlWriter writer(path);
    writer.Write(0, 0.0, true, Distinct(0));
    writer.Write(1, 0.04, false, Distinct(1));
    writer.Commit();
  }
  std::ifstream in(path);
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const nlohmann::json& j = lines[static_cast<std::size_t>(i)];
    const FaceState want = Distinct(i);
    EXPECT_EQ(j["frame"], i);
    EXPECT_NEAR(j["time"].get<double>(), i * 0.04, 1e-9);
    EXPECT_EQ(j["face"], i == 0);
    ASSERT_EQ(j["blendshapes"].size(), std::size_t(kBlendshapeCount));
    for (int b = 0; b < kBlendshapeCount; ++b) {
      const std::string name(kBlendshapeNames[static_cast<std::size_t>(b)]);
      EXPECT_NEAR(j["blendshapes"][name].get<double>(), want.blendshapes[std::size_t(b)], 1e-6);
    }
    EXPECT_NEAR(j["head"]["pitch"].get<double>(), want.head.rx, 1e-6);
    EXPECT_NEAR(j["head"]["yaw"].get<double>(), want.head.ry, 1e-6);
    EXPECT_NEAR(j["head"]["roll"].get<double>(), want.head.rz, 1e-6);
    EXPECT_NEAR(j["head"]["x"].get<double>(), want.head.tx, 1e-6);
    EXPECT_NEAR(j["head"]["z"].get<double>(), want.head.tz, 1e-6);
    EXPECT_NEAR(j["gaze"]["left"]["yaw"].get<double>(), want.left_eye.yaw, 1e-6);
    EXPECT_NEAR(j["gaze"]["right"]["pitch"].get<double>(), want.right_eye.pitch, 1e-6);
    EXPECT_NEAR(j["tongue"]["jh"].get<double>(), want.tongue.jh, 1e-6);
    EXPECT_NEAR(j["tongue"]["tth"].get<double>(), want.tongue.tth, 1e-6);
  }
}

}  // namespace
}  // namespace avp::io

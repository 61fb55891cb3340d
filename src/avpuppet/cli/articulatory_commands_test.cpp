#include "avpuppet/cli/articulatory_commands.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/pipeline/testing/synthetic_inputs.h"

namespace avp::cli {
namespace {

namespace fs = std::filesystem;
using articulatory::LandmarkColumns;

TEST(ParseLandmarkColumns, NamesEachChoice) {
  EXPECT_EQ(ParseLandmarkColumns("observed"), LandmarkColumns::kObserved);
  EXPECT_EQ(ParseLandmarkColumns("model"), LandmarkColumns::kModel);
  EXPECT_EQ(ParseLandmarkColumns("both"), LandmarkColumns::kBoth);
  EXPECT_EQ(ParseLandmarkColumns("none"), LandmarkColumns::kNone);
  EXPECT_THROW(ParseLandmarkColumns("Observed"), std::invalid_argument);
  EXPECT_THROW(ParseLandmarkColumns(""), std::invalid_argument);
}

TEST(ParseImageSize, GivesThatFrameSize) {
  EXPECT_FALSE(ParseImageSize("").has_value());
  const std::optional<articulatory::ImageSize> size = ParseImageSize("720x576");
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(size->width, 720);
  EXPECT_EQ(size->height, 576);
  for (const char* bad : {"720", "720x", "x576", "720X576", "720x576x", "0x576", "720x-1", "a x b"})
    EXPECT_THROW(ParseImageSize(bad), std::invalid_argument) << bad;
}

class RunParamsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    csv_ = pipeline::testing::WriteLandmarkCsv(
        dir_ / "speaker.csv", articulatory::testing::SyntheticSequence({.frames = 300}));
  }
  ParamsFlags Flags(const std::string& output) const {
    ParamsFlags f;
    f.input = csv_.string();
    f.output = (dir_ / output).string();
    f.quiet = true;
    return f;
  }
  avp::testing::TempDir dir_;
  fs::path csv_;
};

TEST_F(RunParamsTest, CalibratesOnALandmarkTableAndSavesTheModel) {
  ParamsFlags f = Flags("out/self.csv");
  f.save_model = (dir_ / "self.json").string();
  f.landmarks = "both";
  ASSERT_EQ(RunParams(f), 0);
  const std::vector<articulatory::ParamsRecord> rows = articulatory::ReadParamsCsv(f.output);
  ASSERT_EQ(rows.size(), 300u);
  for (const articulatory::ParamsRecord& r : rows) {
    EXPECT_TRUE(r.success);
    EXPECT_TRUE(r.has_landmarks);
    EXPECT_TRUE(r.has_reconstruction);
  }
  EXPECT_EQ(articulatory::LoadModel(f.save_model).provenance.speaker, "speaker");

  // The saved model, given back, fits the same parameters.
  ParamsFlags again = Flags("given.csv");
  again.model.model = f.save_model;
  ASSERT_EQ(RunParams(again), 0);
  const std::vector<articulatory::ParamsRecord> given = articulatory::ReadParamsCsv(again.output);
  ASSERT_EQ(given.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t k = 0; k < rows[i].parameters.size(); ++k)
      EXPECT_NEAR(given[i].parameters[k], rows[i].parameters[k], 1e-3) << "frame " << i;
}

TEST_F(RunParamsTest, BoundsTheParameters) {
  ParamsFlags f = Flags("bounded.csv");
  f.bound = 0.25;
  f.image_size = "720x576";
  ASSERT_EQ(RunParams(f), 0);
  for (const articulatory::ParamsRecord& r : articulatory::ReadParamsCsv(f.output))
    for (double p : r.parameters) EXPECT_LE(std::abs(p), 0.25 + 1e-3);
}

TEST_F(RunParamsTest, BadFlagsWriteNothing) {
  ParamsFlags f = Flags("bad.csv");
  f.landmarks = "all";
  EXPECT_THROW(RunParams(f), std::invalid_argument);
  f = Flags("bad.csv");
  f.image_size = "720";
  EXPECT_THROW(RunParams(f), std::invalid_argument);
  f = Flags("bad.csv");
  f.appearance = (dir_ / "missing.json").string();
  EXPECT_ANY_THROW(RunParams(f));
  EXPECT_FALSE(fs::exists(dir_ / "bad.csv"));
}

}  // namespace
}  // namespace avp::cli

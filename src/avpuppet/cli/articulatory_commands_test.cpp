#include "avpuppet/cli/articulatory_commands.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "avpuppet/articulatory/face_template.h"
#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/io/landmark_csv.h"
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

// --help of track and params lists every column the command can write, with its unit.
TEST(ColumnHelp, TrackAndParamsNameEveryColumnWithItsUnit) {
  CLI::App app;
  RegisterTrack(app);
  RegisterParams(app);
  const std::string track = app.get_subcommand("track")->help();
  const std::string params = app.get_subcommand("params")->help();
  const auto expect_listed = [](const std::string& help, const std::vector<io::ColumnDoc>& all) {
    for (const io::ColumnDoc& column : all) {
      // Numbered runs (x_0..x_67) and the blendshapes are named by their first and last.
      const bool run = column.name.find_first_of("0123456789") != std::string::npos ||
                       FindBlendshape(column.name).has_value();
      if (run) continue;
      EXPECT_NE(help.find(column.name), std::string::npos) << column.name;
      EXPECT_NE(help.find("[" + column.unit + "]"), std::string::npos) << column.unit;
    }
  };
  expect_listed(track, io::LandmarkCsvColumns());
  expect_listed(params, articulatory::ParamsCsvColumns(LandmarkColumns::kBoth, true));
  for (const char* run : {"x_0..x_67", "y_0..y_67"}) {
    EXPECT_NE(track.find(run), std::string::npos) << run;
    EXPECT_NE(params.find(run), std::string::npos) << run;
  }
  for (const char* named : {"mx_0..mx_67", "browDownLeft..tongueOut", "gaze_r_pitch [rad]", "[mm]",
                            "[rad]", "[SD]", "OUTPUT.json"})
    EXPECT_NE(params.find(named), std::string::npos) << named;
  EXPECT_NE(track.find("OUTPUT.json"), std::string::npos);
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

// The face template turned by `pose`, seen through `camera`: what a tracker finds.
Shape68 Seen(const articulatory::HeadPose& pose, const articulatory::Camera& camera) {
  const articulatory::Rotation3 r = articulatory::CameraFromHead(pose);
  Shape68 shape;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const articulatory::Point3& t = articulatory::kFaceTemplateMm[static_cast<std::size_t>(i)];
    const double x = r[0] * t.x + r[1] * t.y + r[2] * t.z + pose.tx_mm;
    const double y = r[3] * t.x + r[4] * t.y + r[5] * t.z + pose.ty_mm;
    const double z = r[6] * t.x + r[7] * t.y + r[8] * t.z + pose.tz_mm;
    shape[i] = {camera.cx + camera.focal_px * x / z, camera.cy + camera.focal_px * y / z};
  }
  return shape;
}

// pose_R* are the head's rotation in the camera frame, as OpenFace's are: a head turned 17
// degrees and nodding about 11 reads so on every frame, not centred on the speaker's mean.
TEST_F(RunParamsTest, ThePoseColumnsAreAbsoluteRotations) {
  ParamsFlags calibrate = Flags("self.csv");
  calibrate.save_model = (dir_ / "self.json").string();
  ASSERT_EQ(RunParams(calibrate), 0);

  const articulatory::Camera camera{800.0, 319.5, 239.5};
  std::vector<TrackRecord> track;
  std::vector<articulatory::HeadPose> truth;
  for (int i = 0; i < 50; ++i) {
    articulatory::HeadPose& pose = truth.emplace_back();
    pose.ry_rad = 0.3 + 0.05 * std::sin(i / 5.0);
    pose.rx_rad = 0.2 + 0.03 * std::cos(i / 7.0);
    pose.tx_mm = 20.0, pose.ty_mm = -10.0, pose.tz_mm = 900.0;
    TrackRecord& r = track.emplace_back();
    r.frame = i;
    r.timestamp_s = i / 25.0;
    r.success = true;
    r.confidence = 1.0;
    r.landmarks = Seen(pose, camera);
  }
  io::TrackMetadata metadata;
  metadata.width = 640, metadata.height = 480, metadata.fps = 25;
  metadata.camera = io::PinholeCamera{camera.focal_px, camera.cx, camera.cy, ""};
  io::WriteLandmarkCsv(dir_ / "turned.csv", track, metadata);

  ParamsFlags f = Flags("turned-params.csv");
  f.input = (dir_ / "turned.csv").string();
  f.model.model = calibrate.save_model;
  ASSERT_EQ(RunParams(f), 0);
  const std::vector<articulatory::ParamsRecord> rows = articulatory::ReadParamsCsv(f.output);
  ASSERT_EQ(rows.size(), truth.size());
  // The speaker model is the synthetic face's, not the template's: the speech deformation it
  // takes out before the fit tilts the template a few degrees and moves it by a few percent.
  // Centred on the mean, the angles would be 0 +- 0.05.
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_NEAR(rows[i].pose.ry_rad, truth[i].ry_rad, 0.02) << "frame " << i;
    EXPECT_NEAR(rows[i].pose.rx_rad, truth[i].rx_rad, 0.06) << "frame " << i;
    EXPECT_NEAR(rows[i].pose.tz_mm, truth[i].tz_mm, 45.0) << "frame " << i;
    // From frame to frame they follow the head: the turn closely, the nod to within a fifth
    // (the jaw's loading takes some of it).
    EXPECT_NEAR(rows[i].pose.ry_rad - rows[0].pose.ry_rad, truth[i].ry_rad - truth[0].ry_rad, 5e-3)
        << "frame " << i;
    EXPECT_NEAR(rows[i].pose.rx_rad - rows[0].pose.rx_rad, truth[i].rx_rad - truth[0].rx_rad,
                0.2 * 0.06)
        << "frame " << i;
  }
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

#include "avpuppet/articulatory/params_table.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include <fstream>

#include "avpuppet/articulatory/calibration.h"
#include "avpuppet/articulatory/testing/synthetic_face.h"
#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/io/csv_reader.h"

namespace avp::articulatory {
namespace {

using avp::testing::ErrorOf;
using avp::testing::TempDir;

struct Fixture {
  std::vector<TrackRecord> track;
  ArticulatoryModel model;
};

Fixture Make() {
  Fixture f;
  std::vector<Shape68> shapes;
  int index = 0;
  for (const auto& frame : testing::SyntheticSequence({.frames = 200})) {
    TrackRecord& r = f.track.emplace_back();
    r.frame = index;
    r.timestamp_s = index / 25.0;
    r.success = index % 17 != 5;  // a few failed frames
    r.confidence = r.success ? 0.9 : 0.0;
    r.landmarks = frame.observed;
    if (r.success) shapes.push_back(frame.observed);
    ++index;
  }
  f.model = TrainModel(shapes, {});
  return f;
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path) << text;
}

TEST(ParamsTable, RoundTripKeepsParametersPoseAndLandmarks) {
  const Fixture f = Make();
  TempDir dir;
  const Camera camera = Camera::ForImage(640, 480);
  std::vector<ParamsRecord> written;
  ParamsCsvWriter writer(dir / "p.csv", LandmarkColumns::kBoth);
  for (const TrackRecord& r : f.track) {
    written.push_back(ComputeParams(f.model, r, camera, {}));
    writer.Write(written.back());
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "p.csv"));  // not before Commit
  writer.Commit();
  const std::vector<ParamsRecord> back = ReadParamsCsv(dir / "p.csv");
  ASSERT_EQ(back.size(), written.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].frame, written[i].frame);
    EXPECT_EQ(back[i].success, written[i].success);
    if (!back[i].success) {
      EXPECT_FALSE(back[i].has_landmarks);
      continue;
    }
    for (int k = 0; k < kParameterCount; ++k)
      EXPECT_NEAR(back[i].parameters[k], written[i].parameters[k], 5e-5);
    EXPECT_NEAR(back[i].pose.tz_mm, written[i].pose.tz_mm, 5e-3);
    EXPECT_NEAR(back[i].head_to_image.scale, written[i].head_to_image.scale, 1e-6);
    ASSERT_TRUE(back[i].has_landmarks && back[i].has_reconstruction);
    const int lip = landmark::kLowerLipBottom;
    EXPECT_NEAR(back[i].landmarks[lip].y, written[i].landmarks[lip].y, 5e-4);
    EXPECT_NEAR(back[i].reconstruction[lip].y, written[i].reconstruction[lip].y, 5e-4);
    EXPECT_NEAR(back[i].eyelid.left, written[i].eyelid.left, 5e-5);
    EXPECT_NEAR(back[i].eyelid.right, written[i].eyelid.right, 5e-5);
    // Without an appearance model the tongue follows the jaw: jh is jaw1, the rest at rest.
    EXPECT_NEAR(back[i].tongue.jh, written[i].parameters[kJaw1], 5e-5);
    EXPECT_EQ(back[i].tongue.Shape(), TongueShape{});
  }
}

TEST(ParamsTable, AppearanceReadingsAndGapsRoundTrip) {
  const Fixture f = Make();
  TempDir dir;
  ParamsCsvWriter writer(dir / "p.csv", LandmarkColumns::kNone);
  appearance::AppearanceReading state;
  state.eyes_measured = state.tongue_measured = true;
  state.eyelid = {0.25, appearance::AppearanceReading::kUnknown};  // the right eye's crop failed
  state.tongue = {1.5, -0.5, 0.75, appearance::AppearanceReading::kUnknown};
  const TrackRecord& face =
      *std::find_if(f.track.begin(), f.track.end(), [](const TrackRecord& r) { return r.success; });
  ParamsRecord written = ComputeParams(f.model, face, {}, {}, &state);
  written.mouth_interior = 1.25;
  writer.Write(written);
  written.mouth_interior = ParamsRecord::kUnknown;  // a landmark table's row: not measured
  written.frame += 1;
  writer.Write(written);
  writer.Commit();
  const std::vector<ParamsRecord> rows = ReadParamsCsv(dir / "p.csv");
  EXPECT_EQ(rows.at(0).mouth_interior, 1.25);
  EXPECT_TRUE(std::isnan(rows.at(1).mouth_interior));
  const ParamsRecord back = rows.at(0);
  EXPECT_EQ(back.eyelid.left, 0.25);
  EXPECT_TRUE(std::isnan(back.eyelid.right));  // an empty cell, not a made-up value
  EXPECT_NEAR(back.tongue.jh, written.parameters[kJaw1], 5e-5);
  EXPECT_EQ(back.tongue.tb, 1.5);
  EXPECT_EQ(back.tongue.td, -0.5);
  EXPECT_EQ(back.tongue.ttv, 0.75);
  EXPECT_TRUE(std::isnan(back.tongue.tth));
}

TEST(ParamsTable, ParametersOnlyTableHasNoLandmarkColumns) {
  const Fixture f = Make();
  TempDir dir;
  ParamsCsvWriter writer(dir / "p.csv", LandmarkColumns::kNone);
  for (const TrackRecord& r : f.track) writer.Write(ComputeParams(f.model, r, {}, {}));
  writer.Commit();
  std::ifstream in(dir / "p.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header,
            "frame,face_id,timestamp,confidence,success,pose_Tx,pose_Ty,pose_Tz,pose_Rx,pose_Ry,"
            "pose_Rz,head_x,head_y,head_scale,jaw1,lips1,lips2,lips3,eyebrow,eyelid_l,eyelid_r,"
            "tongue_jh,tongue_tb,tongue_td,tongue_ttv,tongue_tth,fit_error,mouth_interior");
  EXPECT_FALSE(ReadParamsCsv(dir / "p.csv")[0].has_landmarks);
}

TEST(ParamsTable, TheSidecarGivesEveryColumnsUnitTheInputAndTheCamera) {
  const Fixture f = Make();
  TempDir dir;
  struct Layout {
    LandmarkColumns landmarks;
    bool face_state;
  };
  for (const Layout& layout :
       {Layout{LandmarkColumns::kNone, false}, Layout{LandmarkColumns::kObserved, true},
        Layout{LandmarkColumns::kBoth, true}}) {
    const std::filesystem::path path = dir / "p.csv";
    ParamsCsvWriter writer(path, layout.landmarks, layout.face_state);
    const FaceState state;
    for (const TrackRecord& r : f.track) writer.Write(ComputeParams(f.model, r, {}, {}), &state);
    ParamsMetadata metadata;
    metadata.source = "clip.csv";
    metadata.frame_size = ImageSize{360, 288};
    metadata.fps = 25;
    metadata.camera = Camera{727.9, 179.5, 143.5};
    metadata.camera_origin = "the camera the landmark table's sidecar records";
    metadata.speaker = "s1";
    writer.Commit(metadata);
    std::ifstream in(path);
    std::string header;
    std::getline(in, header);
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "p.csv.json"));
    EXPECT_EQ(j["format"], "avpuppet-params-sidecar");
    EXPECT_EQ(j["source"], "clip.csv");
    EXPECT_EQ(j["frame_size"]["width"], 360);
    EXPECT_EQ(j["camera"]["focal_px"], 727.9);
    EXPECT_EQ(j["camera"]["origin"], "the camera the landmark table's sidecar records");
    EXPECT_EQ(j["speaker_model"]["speaker"], "s1");
    EXPECT_EQ(j["rows"], f.track.size());
    std::string names;
    for (const nlohmann::json& column : j["columns"]) {
      names += (names.empty() ? "" : ",") + column["name"].get<std::string>();
      EXPECT_FALSE(column["unit"].get<std::string>().empty()) << column;
      EXPECT_FALSE(column["description"].get<std::string>().empty()) << column;
    }
    EXPECT_EQ(names, header);
    const auto unit = [&](const std::string& name) {
      for (const nlohmann::json& column : j["columns"])
        if (column["name"] == name) return column["unit"].get<std::string>();
      return std::string("(absent)");
    };
    EXPECT_EQ(unit("pose_Tz"), "mm");
    EXPECT_EQ(unit("pose_Ry"), "rad");
    EXPECT_EQ(unit("jaw1"), "SD");
    EXPECT_EQ(unit("eyelid_l"), "0..1");
    if (layout.face_state) {
      EXPECT_EQ(unit("jawOpen"), "0..1");
      EXPECT_EQ(unit("gaze_r_pitch"), "rad");
    }
    EXPECT_EQ(unit("my_67"), layout.landmarks == LandmarkColumns::kBoth ? "px" : "(absent)");
  }
}

// With the driven set: the avatar's channels renamed measured_ in place, driven_ at the end; read
// back, the measured set (render re-renders the table as measured).
TEST(ParamsTable, MeasuredBesideDrivenReadsAsMeasured) {
  const Fixture f = Make();
  TempDir dir;
  ParamsCsvWriter table(dir / "p.csv", LandmarkColumns::kObserved, false,
                        DrivenColumns::kBesideMeasured);
  std::vector<ParamsRecord> measured, driven;
  for (const TrackRecord& r : f.track) {
    measured.push_back(ComputeParams(f.model, r, {}, {}));
    driven.push_back(measured.back());
    driven.back().parameters[kLips2] *= 0.5;
    driven.back().pose.rx_rad += 0.25;
    driven.back().eyelid.left = 0.75;
    table.Write(measured.back(), nullptr, &driven.back());
  }
  EXPECT_THROW(table.Write(measured[0]), std::invalid_argument);
  table.Commit();
  io::CsvReader csv(dir / "p.csv");
  const std::vector<std::string>& channels = AvatarChannelColumns();
  ASSERT_EQ(channels.size(), 18u);
  for (const std::string& name : channels) {
    EXPECT_FALSE(csv.FindColumn(name)) << name;
    EXPECT_TRUE(csv.FindColumn("measured_" + name)) << name;
    EXPECT_TRUE(csv.FindColumn("driven_" + name)) << name;
  }
  EXPECT_EQ(csv.header().back(), "driven_tongue_tth");
  EXPECT_TRUE(csv.FindColumn("head_scale") && csv.FindColumn("x_67"));  // measurements only
  const std::size_t lips2 = csv.Column("driven_lips2"), rx = csv.Column("driven_pose_Rx"),
                    lid = csv.Column("driven_eyelid_l");
  for (std::size_t i = 0; csv.Next(); ++i) {
    if (!measured[i].success) {
      EXPECT_TRUE(csv.Empty(lips2));
      continue;
    }
    EXPECT_NEAR(csv.Number(lips2), driven[i].parameters[kLips2], 5e-5);
    EXPECT_NEAR(csv.Number(rx), driven[i].pose.rx_rad, 5e-6);
    EXPECT_DOUBLE_EQ(csv.Number(lid), 0.75);
  }
  const std::vector<ParamsRecord> back = ReadParamsCsv(dir / "p.csv");
  ASSERT_EQ(back.size(), measured.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    if (!back[i].success) continue;
    for (int k = 0; k < kParameterCount; ++k)
      EXPECT_NEAR(back[i].parameters[k], measured[i].parameters[k], 5e-5);
    EXPECT_NEAR(back[i].pose.rx_rad, measured[i].pose.rx_rad, 5e-6);
    EXPECT_NEAR(back[i].eyelid.left, measured[i].eyelid.left, 5e-5);
    EXPECT_TRUE(back[i].has_landmarks);
  }
  // The sidecar names the same columns, in order.
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "p.csv.json"));
  ASSERT_EQ(j["columns"].size(), csv.header().size());
  for (std::size_t k = 0; k < csv.header().size(); ++k)
    EXPECT_EQ(j["columns"][k]["name"], std::string(csv.header()[k]));
}

TEST(ParamsTable, FaceStateColumnsFollowAndTheRestIsUnchanged) {
  const Fixture f = Make();
  TempDir dir;
  ParamsCsvWriter plain(dir / "plain.csv", LandmarkColumns::kObserved);
  ParamsCsvWriter with(dir / "face.csv", LandmarkColumns::kObserved, /*face_state=*/true);
  FaceState state;
  state[Blendshape::kJawOpen] = 0.25;
  state[Blendshape::kMouthClose] = 0.125;
  state.right_eye.pitch = 0.5;
  for (const TrackRecord& r : f.track) {
    const ParamsRecord record = ComputeParams(f.model, r, {}, {});
    plain.Write(record);
    with.Write(record, &state);
  }
  EXPECT_THROW(with.Write(ComputeParams(f.model, f.track[0], {}, {})), std::invalid_argument);
  plain.Commit();
  with.Commit();
  std::ifstream a(dir / "plain.csv"), b(dir / "face.csv");
  std::string la, lb;
  int rows = 0;
  while (std::getline(a, la) && std::getline(b, lb)) {
    // Each row is the plain row followed by the face state's cells (empty without a face).
    ASSERT_EQ(lb.substr(0, la.size()), la) << rows;
    const std::string extra = lb.substr(la.size());
    if (rows == 0) {
      EXPECT_EQ(extra.substr(0, 25), ",browDownLeft,browDownRig");
      EXPECT_NE(extra.find(",jawOpen,"), std::string::npos);
      EXPECT_EQ(extra.substr(extra.size() - 58),
                ",tongueOut,gaze_l_yaw,gaze_l_pitch,gaze_r_yaw,gaze_r_pitch");
    }
    EXPECT_EQ(std::count(extra.begin(), extra.end(), ','), kBlendshapeCount + 4) << rows;
    if (rows > 0 && f.track[std::size_t(rows - 1)].success) {
      EXPECT_NE(extra.find(",0.2500,"), std::string::npos);
      EXPECT_EQ(extra.substr(extra.size() - 16), ",0.00000,0.50000") << extra;
    }
    ++rows;
  }
  EXPECT_EQ(rows, int(f.track.size()) + 1);
  // The reader takes the table as it takes one without them.
  const std::vector<ParamsRecord> back = ReadParamsCsv(dir / "face.csv");
  ASSERT_EQ(back.size(), f.track.size());
  EXPECT_EQ(back[1].parameters, ReadParamsCsv(dir / "plain.csv")[1].parameters);
}

TEST(ParamsTable, BadTablesNameTheLine) {
  TempDir dir;
  // A table from before face_id: still read.
  const std::string header =
      "frame,timestamp,confidence,success,pose_Tx,pose_Ty,pose_Tz,pose_Rx,pose_Ry,pose_Rz,head_x,"
      "head_y,head_scale,jaw1,lips1,lips2,lips3,eyebrow,fit_error\n";
  const std::string row =
      "0,0.0,0.9,1,1,2,500,0.02,-0.03,0.01,320,240,2,0.5,0.1,-0.2,0.3,0.0,1.2\n";
  const auto error_for = [&](const std::string& text) {
    WriteText(dir / "bad.csv", text);
    return ErrorOf([&] { ReadParamsCsv(dir / "bad.csv"); });
  };
  EXPECT_EQ(error_for(header + row), "");
  EXPECT_NE(error_for("").find("empty file"), std::string::npos);
  EXPECT_NE(error_for("frame,timestamp,success\n0,0,1\n").find(":1: missing column 'pose_Tx'"),
            std::string::npos);
  EXPECT_NE(error_for(header + "0,0.0,0.9,1,1,2\n").find(":2: expected 19 cells, found 6"),
            std::string::npos);
  std::string nan_row = row;
  nan_row.replace(nan_row.find("0.5"), 3, "nan");
  EXPECT_NE(error_for(header + nan_row).find(":2: bad value 'nan' in column 'jaw1'"),
            std::string::npos);
  std::string text_row = row;
  text_row.replace(text_row.find("0.1,"), 3, "abc");
  EXPECT_NE(error_for(header + text_row).find("column 'lips1'"), std::string::npos);
  EXPECT_NE(error_for(header + row + row).find(":3: frame 0 does not follow frame 0"),
            std::string::npos);
  EXPECT_NE(error_for(header + "-1" + row.substr(1)).find("frame = -1 is out of range"),
            std::string::npos);
  // Finite but no measurement of a face: refused with the line, the column and the range.
  std::string huge_jaw = row;
  huge_jaw.replace(huge_jaw.find("0.5"), 3, "1e308");
  EXPECT_NE(error_for(header + huge_jaw).find(":2: jaw1 = 1e+308 is out of range (within +-100"),
            std::string::npos)
      << error_for(header + huge_jaw);
  std::string huge_scale = row;
  huge_scale.replace(huge_scale.find(",2,0.5"), 2, ",1e308");
  EXPECT_NE(error_for(header + huge_scale).find(":2: head_scale = 1e+308 is out of range"),
            std::string::npos)
      << error_for(header + huge_scale);
  std::string zero_scale = row;
  zero_scale.replace(zero_scale.find(",2,0.5"), 2, ",0");
  EXPECT_NE(error_for(header + zero_scale).find("head_scale = 0 is out of range (above 0"),
            std::string::npos);
  std::string far_frame = row;
  far_frame.replace(0, 1, "99999999");
  EXPECT_NE(error_for(header + row + far_frame)
                .find(":3: frame = 99999999 is out of range (0 to 10,000,000)"),
            std::string::npos)
      << error_for(header + row + far_frame);
  std::string turned = row;
  turned.replace(turned.find("0.02"), 4, "1e9");
  EXPECT_NE(error_for(header + turned).find("pose_Rx = 1e+09 is out of range"), std::string::npos);
}

}  // namespace
}  // namespace avp::articulatory

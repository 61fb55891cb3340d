#include "avpuppet/io/landmark_csv.h"

#include <gtest/gtest.h>

#include <iterator>

#include <clocale>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "avpuppet/core/json_fields.h"
#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/io/test_util.h"

namespace avp::io {
namespace {

namespace fs = std::filesystem;
using testing::ReadText;
using testing::TempDir;
using testing::WriteText;

std::vector<std::string> SplitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return lines;
}

std::vector<std::string> ExpectedColumns() {
  std::vector<std::string> names = {"frame", "face_id", "timestamp", "confidence", "success"};
  for (int i = 0; i < kLandmarkCount; ++i) names.push_back("x_" + std::to_string(i));
  for (int i = 0; i < kLandmarkCount; ++i) names.push_back("y_" + std::to_string(i));
  for (const char* name : {"face_box_x", "face_box_y", "face_box_w", "face_box_h", "box_source"}) {
    names.push_back(name);
  }
  return names;
}

std::string Join(const std::vector<std::string>& cells, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) out += (i ? separator : "") + cells[i];
  return out;
}

TrackRecord Tracked(int frame) {
  TrackRecord r;
  r.frame = frame;
  r.timestamp_s = 1.25;
  r.success = true;
  r.confidence = 0.5;
  r.face_box = {10.5, 20.25, 100, 120.125};
  r.box_source = BoxSource::kTracked;
  for (int i = 0; i < kLandmarkCount; ++i) r.landmarks[i] = {100 + i + 0.125, 200 + i + 0.5};
  return r;
}

TrackRecord Failed(int frame) {
  TrackRecord r;
  r.frame = frame;
  r.timestamp_s = frame / 25.0;
  r.confidence = 0.0;
  r.success = false;
  r.landmarks[3] = {5, 5};  // stale values must not reach the file
  r.face_box = {1, 2, 3, 4};
  return r;
}

std::vector<TrackRecord> RandomRecords(int n) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> coord(-50.0, 2000.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<TrackRecord> records;
  for (int f = 0; f < n; ++f) {
    TrackRecord r;
    r.frame = f;
    r.timestamp_s = f / 29.97;
    r.confidence = unit(rng);
    r.success = f % 7 != 3;
    if (r.success) {
      for (Point2& p : r.landmarks.points) p = {coord(rng), coord(rng)};
      r.face_box = {coord(rng), coord(rng), 50 + 300 * unit(rng), 50 + 300 * unit(rng)};
      r.box_source = f % 5 == 0 ? BoxSource::kDetected : BoxSource::kTracked;
    }
    records.push_back(r);
  }
  return records;
}

using avp::testing::ErrorOf;

TEST(LandmarkCsv, HeaderHasExactlyTheDocumentedColumns) {
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {});
  const std::vector<std::string> lines = Lines(ReadText(dir / "t.csv"));
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(SplitCells(lines[0]), ExpectedColumns());
  EXPECT_EQ(ExpectedColumns().size(), 5u + 136u + 5u);
}

TEST(LandmarkCsv, NumbersUseFixedDecimalsPerColumn) {
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(7)});
  const std::vector<std::string> lines = Lines(ReadText(dir / "t.csv"));
  ASSERT_EQ(lines.size(), 2u);
  const std::vector<std::string> cells = SplitCells(lines[1]);
  ASSERT_EQ(cells.size(), ExpectedColumns().size());
  EXPECT_EQ(cells[0], "7");
  EXPECT_EQ(cells[1], "0");  // face_id
  EXPECT_EQ(cells[2], "1.250000");
  EXPECT_EQ(cells[3], "0.5000");
  EXPECT_EQ(cells[4], "1");
  EXPECT_EQ(cells[5], "100.125");        // x_0
  EXPECT_EQ(cells[5 + 67], "167.125");   // x_67
  EXPECT_EQ(cells[5 + 68], "200.500");   // y_0
  EXPECT_EQ(cells[5 + 136], "10.500");   // face_box_x
  EXPECT_EQ(cells[5 + 139], "120.125");  // face_box_h
  EXPECT_EQ(cells.back(), "tracked");
}

TEST(LandmarkCsv, FailedFramesHaveEmptyLandmarkAndBoxCells) {
  TempDir dir;
  TrackRecord failed = Failed(3);
  failed.confidence = 0.125;
  WriteLandmarkCsv(dir / "t.csv", {failed});
  const std::vector<std::string> lines = Lines(ReadText(dir / "t.csv"));
  ASSERT_EQ(lines.size(), 2u);
  const std::vector<std::string> cells = SplitCells(lines[1]);
  ASSERT_EQ(cells.size(), ExpectedColumns().size());
  EXPECT_EQ(cells[0], "3");
  EXPECT_EQ(cells[1], "0");
  EXPECT_EQ(cells[2], "0.120000");
  EXPECT_EQ(cells[3], "0.1250");
  EXPECT_EQ(cells[4], "0");
  for (std::size_t i = 5; i < cells.size(); ++i) EXPECT_EQ(cells[i], "") << ExpectedColumns()[i];

  const std::vector<TrackRecord> back = ReadLandmarkCsv(dir / "t.csv");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_FALSE(back[0].success);
  EXPECT_EQ(back[0].landmarks, Shape68{});
  EXPECT_EQ(back[0].face_box, Box{});
  EXPECT_EQ(back[0].box_source, BoxSource::kNone);
}

TEST(LandmarkCsv, RoundTripIsExactToPrintedPrecision) {
  TempDir dir;
  const std::vector<TrackRecord> records = RandomRecords(200);
  WriteLandmarkCsv(dir / "a.csv", records);
  const std::vector<TrackRecord> back = ReadLandmarkCsv(dir / "a.csv");
  ASSERT_EQ(back.size(), records.size());
  constexpr double kSlack = 1e-9;  // the decimal-to-binary step on read
  for (std::size_t f = 0; f < records.size(); ++f) {
    const TrackRecord& a = records[f];
    const TrackRecord& b = back[f];
    SCOPED_TRACE(f);
    EXPECT_EQ(b.frame, a.frame);
    EXPECT_NEAR(b.timestamp_s, a.timestamp_s, 5e-7 + kSlack);
    EXPECT_NEAR(b.confidence, a.confidence, 5e-5 + kSlack);
    EXPECT_EQ(b.success, a.success);
    EXPECT_EQ(b.box_source, a.box_source);
    for (int i = 0; i < kLandmarkCount; ++i) {
      EXPECT_NEAR(b.landmarks[i].x, a.landmarks[i].x, 5e-4 + kSlack);
      EXPECT_NEAR(b.landmarks[i].y, a.landmarks[i].y, 5e-4 + kSlack);
    }
    EXPECT_NEAR(b.face_box.left, a.face_box.left, 5e-4 + kSlack);
    EXPECT_NEAR(b.face_box.top, a.face_box.top, 5e-4 + kSlack);
    EXPECT_NEAR(b.face_box.width, a.face_box.width, 5e-4 + kSlack);
    EXPECT_NEAR(b.face_box.height, a.face_box.height, 5e-4 + kSlack);
  }
  // Rewriting what was read gives the same bytes: reading loses nothing that was printed.
  WriteLandmarkCsv(dir / "b.csv", back);
  EXPECT_EQ(ReadText(dir / "a.csv"), ReadText(dir / "b.csv"));
}

TEST(LandmarkCsv, StreamingWriterMatchesWholeTableWriter) {
  TempDir dir;
  const std::vector<TrackRecord> records = {Tracked(0), Failed(1), Tracked(2)};
  WriteLandmarkCsv(dir / "a.csv", records);
  {
    LandmarkCsvWriter writer(dir / "b.csv");
    for (const TrackRecord& r : records) writer.Write(r);
    writer.Commit();
  }
  EXPECT_EQ(ReadText(dir / "a.csv"), ReadText(dir / "b.csv"));
  // The two tables and their sidecars, nothing else.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 4);
}

TEST(LandmarkCsv, WriterWithoutCommitLeavesNoFileAndNoTemporary) {
  TempDir dir;
  {
    LandmarkCsvWriter writer(dir / "t.csv");
    writer.Write(Tracked(0));
    EXPECT_FALSE(fs::exists(dir / "t.csv")) << "the final name must appear only on Commit()";
  }
  EXPECT_TRUE(fs::is_empty(dir.path()));  // neither the table nor its temporary
}

TEST(LandmarkCsv, UncommittedWriterKeepsAnOlderTableIntact) {
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(0)});
  const std::string before = ReadText(dir / "t.csv");
  {
    LandmarkCsvWriter writer(dir / "t.csv");
    writer.Write(Failed(0));
  }
  EXPECT_EQ(ReadText(dir / "t.csv"), before);
}

TEST(LandmarkCsv, WriterInAMissingFolderThrowsNamingTheFile) {
  TempDir dir;
  const std::string message = ErrorOf([&] { LandmarkCsvWriter writer(dir / "no" / "t.csv"); });
  EXPECT_NE(message.find("t.csv"), std::string::npos) << message;
}

TEST(LandmarkCsv, OutputIgnoresTheCLocale) {
  // A comma-decimal locale would turn printf's "1.5" into "1,5" and corrupt the table.
  const char* found = nullptr;
  for (const char* name : {"de_DE.UTF-8", "de_DE.utf8", "fr_FR.UTF-8", "fr_FR.utf8"}) {
    if ((found = std::setlocale(LC_NUMERIC, name))) break;
  }
  if (!found) GTEST_SKIP() << "no comma-decimal locale installed (tried de_DE, fr_FR)";
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(0)});
  const std::vector<TrackRecord> back = ReadLandmarkCsv(dir / "t.csv");
  std::setlocale(LC_NUMERIC, "C");
  const std::vector<std::string> cells = SplitCells(Lines(ReadText(dir / "t.csv"))[1]);
  ASSERT_EQ(cells.size(), ExpectedColumns().size());
  EXPECT_EQ(cells[2], "1.250000");
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].timestamp_s, 1.25);
}

// An OpenFace FeatureExtraction table: ", " separators, face_id, 1-based frames, extra columns,
// no box columns, and zeros in the landmark cells of a failed frame.
std::string OpenFaceTable() {
  std::vector<std::string> names = {"frame",      "face_id", "timestamp",
                                    "confidence", "success", "gaze_0_x"};
  for (int i = 0; i < kLandmarkCount; ++i) names.push_back("x_" + std::to_string(i));
  for (int i = 0; i < kLandmarkCount; ++i) names.push_back("y_" + std::to_string(i));
  names.push_back("p_scale");
  const auto row = [](const std::string& head, double x0, const std::string& success) {
    std::vector<std::string> cells = {head, success, "0.1"};
    for (int i = 0; i < kLandmarkCount; ++i) cells.push_back(std::to_string(x0 + i));
    for (int i = 0; i < kLandmarkCount; ++i) cells.push_back(std::to_string(300.5 + i));
    cells.push_back("1.5");
    return Join(cells, ", ");
  };
  return Join(names, ", ") + "\n" + row("1, 0, 0.000, 0.98", 10.25, "1") + "\n" +
         row("2, 0, 0.040, 0.02", 0.0, "0") + "\n" + row("2, 1, 0.040, 0.90", 99, "1") + "\n" +
         row("3, 0, 0.080, 0.97", 11.5, "1") + "\n";
}

TEST(LandmarkCsv, ReadsOpenFaceTables) {
  TempDir dir;
  WriteText(dir / "of.csv", OpenFaceTable());
  const std::vector<TrackRecord> back = ReadLandmarkCsv(dir / "of.csv");
  ASSERT_EQ(back.size(), 3u) << "the second face (face_id 1) is not avpuppet's one face";
  EXPECT_EQ(back[0].frame, 0) << "OpenFace frames are 1-based";
  EXPECT_EQ(back[1].frame, 1);
  EXPECT_EQ(back[2].frame, 2);
  EXPECT_DOUBLE_EQ(back[1].timestamp_s, 0.04);
  EXPECT_DOUBLE_EQ(back[0].confidence, 0.98);
  EXPECT_TRUE(back[0].success);
  EXPECT_FALSE(back[1].success);
  EXPECT_EQ(back[1].landmarks, Shape68{});
  EXPECT_EQ(back[0].landmarks[0], (Point2{10.25, 300.5}));
  EXPECT_EQ(back[2].landmarks[67], (Point2{11.5 + 67, 300.5 + 67}));
  EXPECT_EQ(back[0].face_box, Box{});
  EXPECT_EQ(back[0].box_source, BoxSource::kNone);
}

TEST(LandmarkCsv, AcceptsSpacesAroundCellsExtraColumnsAndCrlf) {
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(4), Failed(5)});
  // Re-space every cell, append an extra column and end lines with CRLF.
  std::string respaced;
  for (const std::string& line : Lines(ReadText(dir / "t.csv"))) {
    respaced +=
        " " + Join(SplitCells(line), " , ") + (respaced.empty() ? ", extra" : ", 1") + "\r\n";
  }
  WriteText(dir / "s.csv", respaced);
  EXPECT_EQ(ReadLandmarkCsv(dir / "s.csv").size(), 2u);
  const std::vector<TrackRecord> a = ReadLandmarkCsv(dir / "t.csv");
  const std::vector<TrackRecord> b = ReadLandmarkCsv(dir / "s.csv");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].frame, b[i].frame);
    EXPECT_EQ(a[i].landmarks, b[i].landmarks);
    EXPECT_EQ(a[i].face_box, b[i].face_box);
    EXPECT_EQ(a[i].box_source, b[i].box_source);
  }
}

TEST(LandmarkCsv, MissingColumnIsAnErrorNamingFileAndColumn) {
  TempDir dir;
  std::vector<std::string> names = ExpectedColumns();
  names.erase(names.begin() + 5 + 5);  // x_5
  WriteText(dir / "t.csv", Join(names, ",") + "\n");
  const std::string message = ErrorOf([&] { ReadLandmarkCsv(dir / "t.csv"); });
  EXPECT_NE(message.find("t.csv:1:"), std::string::npos) << message;
  EXPECT_NE(message.find("'x_5'"), std::string::npos) << message;

  // avpuppet's own tables must carry the box columns; only OpenFace's may lack them. A table
  // without face_id is one of avpuppet's from before it.
  names = ExpectedColumns();
  names.erase(names.begin() + 1);  // face_id
  names.pop_back();
  WriteText(dir / "t.csv", Join(names, ",") + "\n");
  const std::string box = ErrorOf([&] { ReadLandmarkCsv(dir / "t.csv"); });
  EXPECT_NE(box.find("'box_source'"), std::string::npos) << box;
}

TEST(LandmarkCsv, MalformedRowsAreErrorsNamingFileAndLine) {
  TempDir dir;
  WriteLandmarkCsv(dir / "good.csv", {Tracked(0), Tracked(1)});
  const std::vector<std::string> good = Lines(ReadText(dir / "good.csv"));
  ASSERT_EQ(good.size(), 3u);
  const auto with_cell = [&](std::size_t column, const std::string& value) {
    std::vector<std::string> cells = SplitCells(good[2]);
    cells[column] = value;
    return good[0] + "\n" + good[1] + "\n" + Join(cells, ",") + "\n";
  };
  struct Case {
    std::string text;
    const char* fragment;
  };
  const Case cases[] = {
      {with_cell(5 + 10, "12,5"), "t.csv:3:"},  // one cell too many
      {with_cell(5 + 10, "12.5.1"), "'x_10'"},  // not a number
      {with_cell(5 + 68, ""), "'y_0'"},         // success row without a point
      {with_cell(4, "2"), "'success'"},         // neither 0 nor 1
      {with_cell(0, "1.5"), "'frame'"},         // not an integer
      {with_cell(1, "x"), "'face_id'"},         // not an integer
      {with_cell(5 + 140, "guessed"), "'box_source'"},
      {good[0] + "\n" + good[1] + "\n1,2,3\n", "t.csv:3:"},
      {"", "t.csv"},
      // Control bytes in a bad cell are shown escaped, so the message stays one line.
      {with_cell(5 + 10, "1\r2\x01\x1b[31m"), "bad value '1\\r2\\x01\\x1b[31m' in column 'x_10'"},
  };
  for (const Case& c : cases) {
    WriteText(dir / "t.csv", c.text);
    const std::string message = ErrorOf([&] { ReadLandmarkCsv(dir / "t.csv"); });
    EXPECT_NE(message.find("t.csv"), std::string::npos) << c.fragment << ": " << message;
    EXPECT_NE(message.find(c.fragment), std::string::npos) << c.fragment << ": " << message;
    for (const char ch : message) EXPECT_GE(static_cast<unsigned char>(ch), 0x20) << message;
  }
}

TEST(LandmarkCsv, MissingFileThrowsNamingIt) {
  TempDir dir;
  const std::string message = ErrorOf([&] { ReadLandmarkCsv(dir / "absent.csv"); });
  EXPECT_NE(message.find("absent.csv"), std::string::npos) << message;
}

// ---------------------------------------------------------------------------------------------
// The sidecar: what the video was, beside the table.

TrackMetadata GridMetadata() {
  TrackMetadata m;
  m.source = "grid/s1/bbaf2n.mpg";
  m.description = "mpeg1video 360x288 25 fps";
  m.width = 360;
  m.height = 288;
  m.fps = 25;
  m.native_fps = 25;
  m.camera = PinholeCamera{735.25, 179.5, 143.5, "the first face at 1000 mm"};
  return m;
}

TEST(LandmarkCsvSidecar, RecordsTheVideoTheCameraAndEveryColumnsUnit) {
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(0), Failed(1), Tracked(2)}, GridMetadata());
  ASSERT_TRUE(fs::exists(dir / "t.csv.json"));
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir / "t.csv.json"));
  EXPECT_EQ(j["format"], "avpuppet-track-sidecar");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["table"], "t.csv");
  EXPECT_EQ(j["rows"], 3);
  EXPECT_EQ(j["frame_size"]["width"], 360);
  EXPECT_EQ(j["frame_size"]["height"], 288);
  EXPECT_EQ(j["fps"], 25.0);
  EXPECT_EQ(j["camera"]["model"], "pinhole");
  EXPECT_EQ(j["camera"]["focal_px"], 735.25);
  // Every column of the header, in its order, with a unit and a description.
  const std::vector<std::string> header = SplitCells(Lines(ReadText(dir / "t.csv"))[0]);
  ASSERT_EQ(j["columns"].size(), header.size());
  for (std::size_t i = 0; i < header.size(); ++i) {
    EXPECT_EQ(j["columns"][i]["name"], header[i]);
    EXPECT_FALSE(j["columns"][i]["unit"].get<std::string>().empty()) << header[i];
    EXPECT_FALSE(j["columns"][i]["description"].get<std::string>().empty()) << header[i];
  }
  EXPECT_EQ(j["columns"][5]["unit"], "px");  // x_0
  EXPECT_EQ(j["columns"][2]["unit"], "s");   // timestamp

  const LandmarkTable back = ReadLandmarkTable(dir / "t.csv");
  EXPECT_FALSE(back.openface);
  EXPECT_EQ(back.notice, "");
  ASSERT_TRUE(back.metadata.has_value());
  EXPECT_EQ(back.metadata->source, "grid/s1/bbaf2n.mpg");
  EXPECT_EQ(back.metadata->description, "mpeg1video 360x288 25 fps");
  EXPECT_EQ(back.metadata->width, 360);
  EXPECT_EQ(back.metadata->height, 288);
  EXPECT_EQ(back.metadata->fps, 25.0);
  EXPECT_EQ(back.metadata->native_fps, 25.0);
  ASSERT_TRUE(back.metadata->camera.has_value());
  EXPECT_EQ(back.metadata->camera->focal_px, 735.25);
  EXPECT_EQ(back.metadata->camera->cx, 179.5);
  EXPECT_EQ(back.metadata->camera->cy, 143.5);
  EXPECT_EQ(back.metadata->camera->focal_rule, "the first face at 1000 mm");
  ASSERT_EQ(back.records.size(), 3u);
  EXPECT_EQ(back.records[0].frame, 0) << "avpuppet's frames stay 0-based";
}

TEST(LandmarkCsvSidecar, UnknownVideoLeavesItsFieldsOut) {
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(0)});
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir / "t.csv.json"));
  EXPECT_FALSE(j.contains("frame_size"));
  EXPECT_FALSE(j.contains("camera"));
  EXPECT_FALSE(j.contains("fps"));
  EXPECT_EQ(j["columns"].size(), ExpectedColumns().size());
  const LandmarkTable back = ReadLandmarkTable(dir / "t.csv");
  ASSERT_TRUE(back.metadata.has_value());
  EXPECT_EQ(back.metadata->width, 0);
  EXPECT_FALSE(back.metadata->camera.has_value());
}

TEST(LandmarkCsvSidecar, AppearsOnlyWithTheTable) {
  TempDir dir;
  {
    LandmarkCsvWriter writer(dir / "t.csv");
    writer.Write(Tracked(0));
  }
  EXPECT_TRUE(fs::is_empty(dir.path())) << "neither the table, the sidecar nor a temporary";
  // A table that cannot be renamed into place (its name is a folder) leaves no sidecar.
  fs::create_directory(dir / "taken.csv");
  fs::create_directory(dir / "taken.csv" / "inside");
  LandmarkCsvWriter writer(dir / "taken.csv");
  writer.Write(Tracked(0));
  EXPECT_ANY_THROW(writer.Commit(GridMetadata()));
  EXPECT_FALSE(fs::exists(dir / "taken.csv.json"));
  for (const auto& entry : fs::directory_iterator(dir.path()))
    EXPECT_EQ(entry.path().filename(), "taken.csv") << "left: " << entry.path();
}

TEST(LandmarkCsvSidecar, OurTableWithoutItsSidecarIsStillOurs) {
  // A table copied without its sidecar has face_id, as OpenFace's do, but also box_source,
  // which OpenFace never writes: its frames stay 0-based.
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(0), Tracked(1)}, GridMetadata());
  fs::remove(dir / "t.csv.json");
  const LandmarkTable back = ReadLandmarkTable(dir / "t.csv");
  EXPECT_FALSE(back.openface);
  EXPECT_FALSE(back.metadata.has_value());
  EXPECT_EQ(back.notice, "");
  ASSERT_EQ(back.records.size(), 2u);
  EXPECT_EQ(back.records[0].frame, 0);
  EXPECT_EQ(back.records[1].box_source, BoxSource::kTracked);
}

TEST(LandmarkCsvSidecar, ReadsTablesFromBeforeFaceId) {
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(0), Failed(1)});
  // The same table as avpuppet wrote it before face_id and the sidecar.
  std::string old;
  for (const std::string& line : Lines(ReadText(dir / "t.csv"))) {
    std::vector<std::string> cells = SplitCells(line);
    cells.erase(cells.begin() + 1);
    old += Join(cells, ",") + "\n";
  }
  WriteText(dir / "old.csv", old);
  const LandmarkTable back = ReadLandmarkTable(dir / "old.csv");
  EXPECT_FALSE(back.openface);
  ASSERT_EQ(back.records.size(), 2u);
  EXPECT_EQ(back.records[0].frame, 0);
  EXPECT_EQ(back.records[0].landmarks, Tracked(0).landmarks);
  EXPECT_FALSE(back.records[1].success);
}

TEST(LandmarkCsvSidecar, AChangedTableIsNotDescribedByItsOldSidecar) {
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(0), Tracked(1)}, GridMetadata());
  // Edited after tracking (a row dropped): the sidecar no longer describes it.
  const std::vector<std::string> lines = Lines(ReadText(dir / "t.csv"));
  WriteText(dir / "t.csv", lines[0] + "\n" + lines[1] + "\n");
  const LandmarkTable back = ReadLandmarkTable(dir / "t.csv");
  EXPECT_FALSE(back.metadata.has_value());
  EXPECT_NE(back.notice.find("t.csv.json"), std::string::npos) << back.notice;
  EXPECT_NE(back.notice.find("ignored"), std::string::npos) << back.notice;
  EXPECT_EQ(back.records.size(), 1u);

  // OpenFace's table written where one of ours was: read as OpenFace's, not by the old sidecar.
  WriteLandmarkCsv(dir / "of.csv", {Tracked(0)}, GridMetadata());
  WriteText(dir / "of.csv", OpenFaceTable());
  const LandmarkTable openface = ReadLandmarkTable(dir / "of.csv");
  EXPECT_TRUE(openface.openface);
  EXPECT_FALSE(openface.metadata.has_value());
  EXPECT_FALSE(openface.notice.empty());
  ASSERT_FALSE(openface.records.empty());
  EXPECT_EQ(openface.records[0].frame, 0) << "OpenFace's 1-based frames";
}

TEST(LandmarkCsvSidecar, ABadSidecarIsAnErrorNamingIt) {
  TempDir dir;
  WriteLandmarkCsv(dir / "t.csv", {Tracked(0)}, GridMetadata());
  const nlohmann::json good = nlohmann::json::parse(ReadText(dir / "t.csv.json"));
  const auto with = [&](const char* field, const nlohmann::json& value) {
    nlohmann::json j = good;
    j[field] = value;
    return j.dump();
  };
  nlohmann::json no_focal = good;
  no_focal["camera"].erase("focal_px");
  nlohmann::json other_model = good;
  other_model["camera"]["model"] = "fisheye";
  struct Case {
    std::string text;
    const char* fragment;
  };
  const Case cases[] = {
      {"{", "not valid JSON"},
      {with("format", "avpuppet-articulatory-model"), "not an avpuppet-track-sidecar file"},
      {with("version", 99), "version 99 is not supported"},
      {with("digest", 7), "digest must be a string"},
      {with("frame_size", {{"width", 0}, {"height", 288}}), "width must be 1 to 100000 px"},
      {with("frame_size", {{"width", 360.5}, {"height", 288}}), "width must be an integer"},
      {with("fps", -25), "fps is out of range"},
      {no_focal.dump(), "missing focal_px"},
      {other_model.dump(), "camera model must be \"pinhole\""},
      {with("source", 3), "source must be a string"},
  };
  for (const Case& c : cases) {
    WriteText(dir / "t.csv.json", c.text);
    const std::string message = ErrorOf([&] { ReadLandmarkTable(dir / "t.csv"); });
    EXPECT_NE(message.find("t.csv.json"), std::string::npos) << c.fragment << ": " << message;
    EXPECT_NE(message.find(c.fragment), std::string::npos) << c.fragment << ": " << message;
  }
}

TEST(LandmarkCsv, AParameterTableIsRefusedNamingIt) {
  TempDir dir;
  std::vector<std::string> names = ExpectedColumns();
  names.insert(names.begin() + 5, "jaw1");
  WriteText(dir / "p.csv", Join(names, ",") + "\n");
  const std::string message = ErrorOf([&] { ReadLandmarkCsv(dir / "p.csv"); });
  EXPECT_NE(message.find("p.csv: a parameter table"), std::string::npos) << message;
}

TEST(TableSidecar, IsNamedAfterTheWholeTableName) {
  EXPECT_EQ(SidecarPath("dir/clip.csv"), fs::path("dir/clip.csv.json"));
  EXPECT_EQ(SidecarPath("clip"), fs::path("clip.json"));
}

TEST(TableSidecar, DigestInPiecesIsTheDigestOfTheWhole) {
  json_fields::DigestBuilder pieces;
  for (const char* piece : {"frame,", "", "timestamp\n", "0,0.5\n"}) pieces.Add(piece);
  EXPECT_EQ(pieces.Hex(), json_fields::Digest("frame,timestamp\n0,0.5\n"));
  EXPECT_NE(pieces.Hex(), json_fields::Digest("frame,timestamp\n0,0.6\n"));
}

}  // namespace
}  // namespace avp::io

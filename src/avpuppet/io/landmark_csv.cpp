#include "avpuppet/io/landmark_csv.h"

#include "avpuppet/core/atomic_file.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>

#include "avpuppet/io/csv_reader.h"
#include "avpuppet/io/text_util.h"

#include "avpuppet/core/json_fields.h"

namespace avp::io {

namespace fs = std::filesystem;
using internal::AppendFixed;
using internal::OneLine;

namespace {

constexpr int kCoordinateDecimals = 3;
constexpr int kTimestampDecimals = 6;
constexpr int kConfidenceDecimals = 4;
// 140 landmark and box cells plus the leading four: the empty cells of a failed frame.
constexpr int kGeometryCells = 2 * kLandmarkCount + 4;

const std::string& Header() {
  static const std::string header = [] {
    std::string h;
    for (const ColumnDoc& column : LandmarkCsvColumns()) (h += h.empty() ? "" : ",") += column.name;
    return h + "\n";
  }();
  return header;
}

std::string_view BoxSourceName(BoxSource source) {
  switch (source) {
    case BoxSource::kDetected:
      return "detected";
    case BoxSource::kTracked:
      return "tracked";
    case BoxSource::kNone:
      break;
  }
  return {};
}

void AppendRow(std::string& row, const TrackRecord& r) {
  internal::AppendInt(row, r.frame);
  row += ",0,";  // face_id: the one face
  AppendFixed(row, r.timestamp_s, kTimestampDecimals);
  row += ',';
  AppendFixed(row, r.confidence, kConfidenceDecimals);
  row += r.success ? ",1" : ",0";
  if (!r.success) {
    row.append(kGeometryCells + 1, ',');  // + 1: the empty box_source cell
    row += '\n';
    return;
  }
  for (const Point2& p : r.landmarks.points) {
    row += ',';
    AppendFixed(row, p.x, kCoordinateDecimals);
  }
  for (const Point2& p : r.landmarks.points) {
    row += ',';
    AppendFixed(row, p.y, kCoordinateDecimals);
  }
  for (double v : {r.face_box.left, r.face_box.top, r.face_box.width, r.face_box.height}) {
    row += ',';
    AppendFixed(row, v, kCoordinateDecimals);
  }
  row += ',';
  row += BoxSourceName(r.box_source);
  row += '\n';
}

nlohmann::ordered_json SidecarFields(const TrackMetadata& m) {
  nlohmann::ordered_json j;
  j["format"] = kTrackSidecarFormat;
  j["version"] = kTrackSidecarVersion;
  j["frame_numbering"] = "0-based";
  if (!m.source.empty()) j["source"] = m.source;
  if (!m.description.empty()) j["source_description"] = m.description;
  if (m.width > 0 && m.height > 0)
    j["frame_size"] = {{"width", m.width}, {"height", m.height}, {"unit", "px"}};
  if (m.fps > 0) j["fps"] = m.fps;
  if (m.native_fps > 0) j["native_fps"] = m.native_fps;
  if (m.camera) {
    j["camera"] = {{"model", "pinhole"}, {"focal_px", m.camera->focal_px},
                   {"cx", m.camera->cx}, {"cy", m.camera->cy},
                   {"unit", "px"},       {"focal_rule", m.camera->focal_rule}};
  }
  return j;
}

}  // namespace

const std::vector<ColumnDoc>& LandmarkCsvColumns() {
  static const std::vector<ColumnDoc> columns = [] {
    std::vector<ColumnDoc> c = {
        {"frame", "index",
         "the frame's number in the video, 0-based (with --fps, in the resampled sequence)"},
        {"face_id", "index", "the face: always 0, one face per frame (OpenFace's column)"},
        {"timestamp", "s", "the frame's time from the start of the video"},
        {"confidence", "0..1",
         "the face verifier's belief that the box holds a face (0.5 at the HOG detector's "
         "threshold)"},
        {"success", "0/1", "1: a face on this frame; 0: none, and the cells after are empty"},
    };
    for (const char* axis : {"x", "y"})
      for (int i = 0; i < kLandmarkCount; ++i)
        c.push_back(
            {std::string(axis) + "_" + std::to_string(i), "px",
             std::string(axis[0] == 'x' ? "x (rightwards)" : "y (downwards)") +
                 " of the landmark the column's name numbers (iBUG 68 scheme), 0-based image "
                 "pixels"});
    c.push_back({"face_box_x", "px", "the face box the landmarks were fitted in: left edge"});
    c.push_back({"face_box_y", "px", "the face box: top edge"});
    c.push_back({"face_box_w", "px", "the face box: width"});
    c.push_back({"face_box_h", "px", "the face box: height"});
    c.push_back({"box_source", "label",
                 "detected: a face detector found the box on this frame; tracked: the box came "
                 "from the previous frame's landmarks"});
    return c;
  }();
  return columns;
}

struct LandmarkCsvWriter::Impl {
  explicit Impl(fs::path path) : file(std::move(path)) {}
  TableWithSidecar file;
  std::string row;  // reused: one row's text, so Write() allocates nothing after the first call
};

LandmarkCsvWriter::LandmarkCsvWriter(fs::path path) : impl_(new Impl(std::move(path))) {
  impl_->row.reserve(4096);
  try {
    impl_->file.Write(Header());
  } catch (...) {
    delete impl_;
    throw;
  }
}

LandmarkCsvWriter::~LandmarkCsvWriter() { delete impl_; }

void LandmarkCsvWriter::Write(const TrackRecord& record) {
  impl_->row.clear();
  AppendRow(impl_->row, record);
  impl_->file.Write(impl_->row);
}

void LandmarkCsvWriter::Commit(const TrackMetadata& metadata) {
  impl_->file.Commit(SidecarFields(metadata), LandmarkCsvColumns());
}

void WriteLandmarkCsv(const fs::path& path, const std::vector<TrackRecord>& records,
                      const TrackMetadata& metadata) {
  LandmarkCsvWriter writer(path);
  for (const TrackRecord& record : records) writer.Write(record);
  writer.Commit(metadata);
}

namespace {

constexpr std::size_t kAbsent = static_cast<std::size_t>(-1);

struct Columns {
  std::size_t frame = kAbsent;
  std::size_t timestamp = kAbsent;
  std::size_t confidence = kAbsent;
  std::size_t success = kAbsent;
  std::size_t face_id = kAbsent;
  std::array<std::size_t, kLandmarkCount> x{};
  std::array<std::size_t, kLandmarkCount> y{};
  std::array<std::size_t, 4> box{};
  bool has_box = false;  // all four box columns present
  std::size_t box_source = kAbsent;
};

// `ours`: avpuppet's table, which must have the box columns; OpenFace's may lack them.
Columns FindColumns(const CsvReader& csv, bool ours) {
  Columns c;
  c.face_id = csv.FindColumn("face_id").value_or(kAbsent);
  const auto find = [&](const std::string& name, bool required) {
    return required ? csv.Column(name) : csv.FindColumn(name).value_or(kAbsent);
  };
  c.frame = find("frame", true);
  c.timestamp = find("timestamp", true);
  c.confidence = find("confidence", true);
  c.success = find("success", true);
  for (int i = 0; i < kLandmarkCount; ++i) {
    c.x[static_cast<std::size_t>(i)] = find("x_" + std::to_string(i), true);
  }
  for (int i = 0; i < kLandmarkCount; ++i) {
    c.y[static_cast<std::size_t>(i)] = find("y_" + std::to_string(i), true);
  }
  const std::array<const char*, 4> box_names = {"face_box_x", "face_box_y", "face_box_w",
                                                "face_box_h"};
  for (std::size_t i = 0; i < box_names.size(); ++i) c.box[i] = find(box_names[i], ours);
  c.has_box = std::find(c.box.begin(), c.box.end(), kAbsent) == c.box.end();
  c.box_source = find("box_source", ours);
  return c;
}

// The sidecar's fields, each checked: a sidecar is a user's file like the table.
TrackMetadata MetadataFromJson(const nlohmann::json& j, const std::string& source) {
  using json_fields::Fail;
  using json_fields::Field;
  const auto number = [&](const nlohmann::json& object, const char* name, double lo, double hi) {
    const double v = json_fields::Number(Field(object, name, source), source, name);
    if (v < lo || v > hi) {
      char range[64];
      std::snprintf(range, sizeof range, " is out of range (%g to %g)", lo, hi);
      Fail(source, name + std::string(range));
    }
    return v;
  };
  const auto text = [&](const char* name) {
    return j.contains(name) ? OneLine(json_fields::String(j[name], source, name)) : std::string();
  };
  TrackMetadata m;
  m.source = text("source");
  m.description = text("source_description");
  if (j.contains("frame_size")) {
    const nlohmann::json& size = j["frame_size"];
    for (const char* name : {"width", "height"}) {
      const int v = json_fields::Integer(Field(size, name, source), source, name);
      if (v < 1 || v > 100000) Fail(source, std::string(name) + " must be 1 to 100000 px");
      (name[0] == 'w' ? m.width : m.height) = v;
    }
  }
  if (j.contains("fps")) m.fps = number(j, "fps", 1e-3, 1e4);
  if (j.contains("native_fps")) m.native_fps = number(j, "native_fps", 1e-3, 1e4);
  if (j.contains("camera")) {
    const nlohmann::json& camera = j["camera"];
    if (Field(camera, "model", source) != "pinhole")
      Fail(source, "camera model must be \"pinhole\"");
    PinholeCamera& c = m.camera.emplace();
    c.focal_px = number(camera, "focal_px", 1e-3, 1e7);
    c.cx = number(camera, "cx", -1e6, 1e6);
    c.cy = number(camera, "cy", -1e6, 1e6);
    if (camera.contains("focal_rule"))
      c.focal_rule = OneLine(json_fields::String(camera["focal_rule"], source, "focal_rule"));
  }
  return m;
}

}  // namespace

LandmarkTable ReadLandmarkTable(const fs::path& path) {
  LandmarkTable table;
  if (std::optional<nlohmann::json> j =
          ReadSidecar(path, kTrackSidecarFormat, kTrackSidecarVersion, &table.notice))
    table.metadata = MetadataFromJson(*j, SidecarPath(path).string());
  CsvReader row(path);
  if (row.FindColumn("jaw1"))
    throw std::runtime_error(path.string() +
                             ": a parameter table (avpuppet params), not a landmark table; give "
                             "the landmark CSV of avpuppet track, or the video");
  // OpenFace writes face_id but never box_source; avpuppet wrote neither before face_id came.
  table.openface = !table.metadata && row.FindColumn("face_id") && !row.FindColumn("box_source");
  const Columns c = FindColumns(row, !table.openface);
  std::vector<TrackRecord>& records = table.records;
  while (row.Next()) {
    // A multi-face OpenFace table has one row per face; avpuppet tracks one face per frame.
    if (c.face_id != kAbsent && row.Integer(c.face_id) != 0) continue;

    TrackRecord& r = records.emplace_back();
    r.frame = static_cast<int>(row.Integer(c.frame));
    // OpenFace numbers frames from 1; TrackRecord::frame is 0-based.
    if (table.openface) r.frame -= 1;
    r.timestamp_s = row.Number(c.timestamp);
    r.confidence = row.Number(c.confidence);
    r.success = row.Flag(c.success);
    // A failed frame's cells are empty here and stale or zero in OpenFace: never read them.
    if (!r.success) continue;

    for (std::size_t i = 0; i < static_cast<std::size_t>(kLandmarkCount); ++i) {
      r.landmarks.points[i] = {row.Number(c.x[i]), row.Number(c.y[i])};
    }
    if (c.has_box) {
      r.face_box = {row.Number(c.box[0]), row.Number(c.box[1]), row.Number(c.box[2]),
                    row.Number(c.box[3])};
    }
    if (c.box_source != kAbsent) {
      const std::string_view source = row.Cell(c.box_source);
      if (source == "detected") {
        r.box_source = BoxSource::kDetected;
      } else if (source == "tracked") {
        r.box_source = BoxSource::kTracked;
      } else if (!source.empty()) {
        throw row.BadValue(c.box_source);
      }
    }
  }
  return table;
}

std::vector<TrackRecord> ReadLandmarkCsv(const fs::path& path) {
  return ReadLandmarkTable(path).records;
}

}  // namespace avp::io

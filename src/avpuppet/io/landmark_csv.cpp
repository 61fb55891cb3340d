#include "avpuppet/io/landmark_csv.h"

#include "avpuppet/core/atomic_file.h"

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <unordered_map>

#include "avpuppet/io/csv_reader.h"
#include "avpuppet/io/text_util.h"

namespace avp::io {

namespace fs = std::filesystem;
using internal::AppendFixed;

namespace {

constexpr int kCoordinateDecimals = 3;
constexpr int kTimestampDecimals = 6;
constexpr int kConfidenceDecimals = 4;
// 140 landmark and box cells plus the leading four: the empty cells of a failed frame.
constexpr int kGeometryCells = 2 * kLandmarkCount + 4;

const std::string& Header() {
  static const std::string header = [] {
    std::string h = "frame,timestamp,confidence,success";
    for (const char* axis : {"x_", "y_"}) {
      for (int i = 0; i < kLandmarkCount; ++i) {
        h += ',';
        h += axis;
        h += std::to_string(i);
      }
    }
    h += ",face_box_x,face_box_y,face_box_w,face_box_h,box_source\n";
    return h;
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
  row += ',';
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

}  // namespace

struct LandmarkCsvWriter::Impl {
  explicit Impl(fs::path path) : file(std::move(path)) {}
  AtomicFileWriter file;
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

void LandmarkCsvWriter::Commit() { impl_->file.Commit(); }

void WriteLandmarkCsv(const fs::path& path, const std::vector<TrackRecord>& records) {
  LandmarkCsvWriter writer(path);
  for (const TrackRecord& record : records) writer.Write(record);
  writer.Commit();
}

namespace {

constexpr std::size_t kAbsent = static_cast<std::size_t>(-1);

struct Columns {
  std::size_t frame = kAbsent;
  std::size_t timestamp = kAbsent;
  std::size_t confidence = kAbsent;
  std::size_t success = kAbsent;
  std::size_t face_id = kAbsent;  // OpenFace only
  std::array<std::size_t, kLandmarkCount> x{};
  std::array<std::size_t, kLandmarkCount> y{};
  std::array<std::size_t, 4> box{};
  bool has_box = false;  // all four box columns present
  std::size_t box_source = kAbsent;
};

Columns FindColumns(const CsvReader& csv) {
  Columns c;
  c.face_id = csv.FindColumn("face_id").value_or(kAbsent);
  // OpenFace tables have no box columns; ours must have them all.
  const bool openface = c.face_id != kAbsent;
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
  for (std::size_t i = 0; i < box_names.size(); ++i) c.box[i] = find(box_names[i], !openface);
  c.has_box = std::find(c.box.begin(), c.box.end(), kAbsent) == c.box.end();
  c.box_source = find("box_source", !openface);
  return c;
}

}  // namespace

std::vector<TrackRecord> ReadLandmarkCsv(const fs::path& path) {
  CsvReader row(path);
  const Columns c = FindColumns(row);
  std::vector<TrackRecord> records;
  while (row.Next()) {
    // A multi-face OpenFace table has one row per face; avpuppet tracks one face per frame.
    if (c.face_id != kAbsent && row.Integer(c.face_id) != 0) continue;

    TrackRecord& r = records.emplace_back();
    r.frame = static_cast<int>(row.Integer(c.frame));
    // OpenFace numbers frames from 1; TrackRecord::frame is 0-based.
    if (c.face_id != kAbsent) r.frame -= 1;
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
  return records;
}

}  // namespace avp::io

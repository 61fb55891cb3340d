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

#include "avpuppet/io/text_util.h"

namespace avp::io {

namespace fs = std::filesystem;
using internal::AppendFixed;
using internal::AtLine;
using internal::ParseDouble;
using internal::ParseInt;
using internal::Trim;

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
  fs::path path;
  fs::path tmp;
  std::FILE* file = nullptr;
  std::string row;  // reused: one row's text, so Write() allocates nothing after the first call

  void Abandon() {
    if (file) std::fclose(file);
    file = nullptr;
    std::error_code ignored;
    fs::remove(tmp, ignored);
  }
};

LandmarkCsvWriter::LandmarkCsvWriter(fs::path path) : impl_(new Impl) {
  impl_->path = std::move(path);
  impl_->tmp = PartialPath(impl_->path);
  impl_->file = std::fopen(impl_->tmp.c_str(), "wb");
  if (!impl_->file) {
    const std::string message = impl_->path.string() + ": cannot create " + impl_->tmp.string();
    delete impl_;
    throw std::runtime_error(message);
  }
  // A row is ~1.3 kB; a larger buffer than BUFSIZ keeps write(2) calls rare.
  std::setvbuf(impl_->file, nullptr, _IOFBF, 1 << 16);
  impl_->row.reserve(4096);
  const std::string& header = Header();
  if (std::fwrite(header.data(), 1, header.size(), impl_->file) != header.size()) {
    const std::string message = impl_->path.string() + ": write error";
    impl_->Abandon();
    delete impl_;
    throw std::runtime_error(message);
  }
}

LandmarkCsvWriter::~LandmarkCsvWriter() {
  impl_->Abandon();
  delete impl_;
}

void LandmarkCsvWriter::Write(const TrackRecord& record) {
  if (!impl_->file) throw std::logic_error(impl_->path.string() + ": Write() after Commit()");
  impl_->row.clear();
  AppendRow(impl_->row, record);
  if (std::fwrite(impl_->row.data(), 1, impl_->row.size(), impl_->file) != impl_->row.size()) {
    throw std::runtime_error(impl_->path.string() + ": write error");
  }
}

void LandmarkCsvWriter::Commit() {
  if (!impl_->file) throw std::logic_error(impl_->path.string() + ": Commit() called twice");
  const bool ok = std::fflush(impl_->file) == 0 && !std::ferror(impl_->file);
  const bool closed = std::fclose(impl_->file) == 0;
  impl_->file = nullptr;
  if (!ok || !closed) {
    impl_->Abandon();
    throw std::runtime_error(impl_->path.string() + ": write error");
  }
  CommitPartial(impl_->tmp, impl_->path);
}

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
  std::vector<std::string_view> names;  // as in the header, for error messages
};

void Split(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

Columns FindColumns(const fs::path& path, std::size_t line,
                    const std::vector<std::string_view>& names) {
  std::unordered_map<std::string_view, std::size_t> index;
  for (std::size_t i = 0; i < names.size(); ++i) index.emplace(names[i], i);
  Columns c;
  c.names = names;
  const auto find = [&](const std::string& name, bool required) {
    const auto it = index.find(name);
    if (it != index.end()) return it->second;
    if (required) throw std::runtime_error(AtLine(path, line, "missing column '" + name + "'"));
    return kAbsent;
  };
  c.face_id = find("face_id", false);
  // OpenFace tables have no box columns; ours must have them all.
  const bool openface = c.face_id != kAbsent;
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

class RowParser {
 public:
  RowParser(const fs::path& path, std::size_t line, const std::vector<std::string_view>& names,
            const std::vector<std::string_view>& cells)
      : path_(path), line_(line), names_(names), cells_(cells) {}

  double Number(std::size_t column) const {
    if (const std::optional<double> v = ParseDouble(cells_[column])) return *v;
    throw Error(column);
  }
  long long Integer(std::size_t column) const {
    if (const std::optional<long long> v = ParseInt(cells_[column])) return *v;
    throw Error(column);
  }
  std::string_view Cell(std::size_t column) const { return cells_[column]; }

  std::runtime_error Error(std::size_t column) const {
    return std::runtime_error(AtLine(path_, line_,
                                     "bad value '" + std::string(cells_[column]) + "' in column '" +
                                         std::string(names_[column]) + "'"));
  }

 private:
  const fs::path& path_;
  std::size_t line_;
  const std::vector<std::string_view>& names_;
  const std::vector<std::string_view>& cells_;
};

}  // namespace

std::vector<TrackRecord> ReadLandmarkCsv(const fs::path& path) {
  const std::string text = internal::ReadFileText(path);
  std::vector<TrackRecord> records;
  std::vector<std::string_view> cells;
  std::optional<Columns> columns;
  std::size_t line_number = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view line = std::string_view(text).substr(pos, end - pos);
    pos = end + 1;
    ++line_number;
    if (Trim(line).empty()) continue;
    Split(line, cells);
    if (!columns) {
      columns = FindColumns(path, line_number, cells);
      continue;
    }
    const Columns& c = *columns;
    if (cells.size() != c.names.size()) {
      throw std::runtime_error(AtLine(path, line_number,
                                      "expected " + std::to_string(c.names.size()) +
                                          " cells, found " + std::to_string(cells.size())));
    }
    const RowParser row(path, line_number, c.names, cells);
    // A multi-face OpenFace table has one row per face; avpuppet tracks one face per frame.
    if (c.face_id != kAbsent && row.Integer(c.face_id) != 0) continue;

    TrackRecord& r = records.emplace_back();
    r.frame = static_cast<int>(row.Integer(c.frame));
    // OpenFace numbers frames from 1; TrackRecord::frame is 0-based.
    if (c.face_id != kAbsent) r.frame -= 1;
    r.timestamp_s = row.Number(c.timestamp);
    r.confidence = row.Number(c.confidence);
    const long long success = row.Integer(c.success);
    if (success != 0 && success != 1) throw row.Error(c.success);
    r.success = success == 1;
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
        throw row.Error(c.box_source);
      }
    }
  }
  if (!columns) throw std::runtime_error(path.string() + ": empty file, no header line");
  return records;
}

}  // namespace avp::io

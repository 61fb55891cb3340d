#include "avpuppet/io/csv_reader.h"

#include <cmath>

#include "avpuppet/io/text_util.h"

namespace avp::io {
namespace {

void Split(std::string_view line, std::vector<std::string_view>& cells) {
  cells.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(internal::Trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

}  // namespace

CsvReader::CsvReader(std::filesystem::path path)
    : path_(std::move(path)), text_(internal::ReadFileText(path_)) {
  std::string_view line;
  if (!NextLine(line)) throw std::runtime_error(path_.string() + ": empty file, no header line");
  header_line_ = line_;
  Split(line, names_);
}

bool CsvReader::NextLine(std::string_view& line) {
  while (pos_ < text_.size()) {
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    line = std::string_view(text_).substr(pos_, end - pos_);
    pos_ = end + 1;
    ++line_;
    if (!internal::Trim(line).empty()) return true;
  }
  return false;
}

std::optional<std::size_t> CsvReader::FindColumn(std::string_view name) const {
  for (std::size_t i = 0; i < names_.size(); ++i)
    if (names_[i] == name) return i;
  return std::nullopt;
}

std::size_t CsvReader::Column(std::string_view name) const {
  if (const auto column = FindColumn(name)) return *column;
  throw std::runtime_error(
      internal::AtLine(path_, header_line_, "missing column '" + std::string(name) + "'"));
}

bool CsvReader::Next() {
  std::string_view line;
  if (!NextLine(line)) return false;
  Split(line, cells_);
  if (cells_.size() != names_.size())
    throw Error("expected " + std::to_string(names_.size()) + " cells, found " +
                std::to_string(cells_.size()));
  return true;
}

double CsvReader::Number(std::size_t column) const {
  const std::optional<double> v = internal::ParseDouble(cells_[column]);
  if (!v || !std::isfinite(*v)) throw BadValue(column);
  return *v;
}

long long CsvReader::Integer(std::size_t column) const {
  if (const std::optional<long long> v = internal::ParseInt(cells_[column])) return *v;
  throw BadValue(column);
}

bool CsvReader::Flag(std::size_t column) const {
  const long long v = Integer(column);
  if (v != 0 && v != 1) throw BadValue(column);
  return v == 1;
}

std::runtime_error CsvReader::Error(std::string_view message) const {
  return std::runtime_error(internal::AtLine(path_, line_, message));
}

std::runtime_error CsvReader::BadValue(std::size_t column) const {
  return Error("bad value " + internal::Quoted(cells_[column]) + " in column " +
               internal::Quoted(names_[column]));
}

}  // namespace avp::io

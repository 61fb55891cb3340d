// A comma-separated table read row by row, with errors that name the file, the line and the
// column ("file.csv:12: bad value 'nan' in column 'jaw1'"). The first non-empty line is the
// header; blank lines are skipped; cells are trimmed. Numbers are parsed locale-free and must
// be finite.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace avp::io {

class CsvReader {
 public:
  // Reads the whole file and its header. Throws std::runtime_error if it cannot be read or has
  // no header line.
  explicit CsvReader(std::filesystem::path path);

  const std::vector<std::string_view>& header() const { return names_; }
  std::optional<std::size_t> FindColumn(std::string_view name) const;
  // Throws "<file>:<header line>: missing column '<name>'".
  std::size_t Column(std::string_view name) const;

  // Advances to the next data row. Throws if it has another cell count than the header.
  bool Next();
  std::size_t line() const { return line_; }
  std::string_view Cell(std::size_t column) const { return cells_[column]; }
  bool Empty(std::size_t column) const { return cells_[column].empty(); }
  double Number(std::size_t column) const;
  long long Integer(std::size_t column) const;
  // 0 or 1.
  bool Flag(std::size_t column) const;

  // "<file>:<line>: <message>" for the current row.
  std::runtime_error Error(std::string_view message) const;
  std::runtime_error BadValue(std::size_t column) const;

 private:
  bool NextLine(std::string_view& line);

  std::filesystem::path path_;
  std::string text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
  std::size_t header_line_ = 0;
  std::vector<std::string_view> names_;
  std::vector<std::string_view> cells_;
};

}  // namespace avp::io

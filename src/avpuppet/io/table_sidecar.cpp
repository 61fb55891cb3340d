#include "avpuppet/io/table_sidecar.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

namespace avp::io {

namespace fs = std::filesystem;

fs::path SidecarPath(const fs::path& table) {
  fs::path sidecar = table;
  sidecar += ".json";
  return sidecar;
}

std::string DescribeColumns(std::span<const ColumnDoc> columns, std::size_t width) {
  constexpr std::size_t kIndent = 2;
  std::vector<std::pair<std::string, const ColumnDoc*>> lines;  // name (or run), its doc
  std::size_t name_width = 0;
  for (std::size_t i = 0; i < columns.size();) {
    std::size_t end = i + 1;
    while (end < columns.size() && columns[end].unit == columns[i].unit &&
           columns[end].description == columns[i].description)
      ++end;
    std::string name = columns[i].name;
    if (end - i > 1) name += ".." + columns[end - 1].name;
    name_width = std::max(name_width, name.size());
    lines.emplace_back(std::move(name), &columns[i]);
    i = end;
  }
  std::string text;
  const std::size_t hang = kIndent + name_width + 2;
  for (const auto& [name, doc] : lines) {
    std::string line = std::string(kIndent, ' ') + name;
    line.resize(hang, ' ');
    std::string words =
        doc->unit.empty() ? doc->description : "[" + doc->unit + "] " + doc->description;
    // Greedy wrapping at spaces, continuation lines under the description.
    std::size_t column = line.size();
    std::size_t start = 0;
    while (start < words.size()) {
      std::size_t space = words.find(' ', start);
      if (space == std::string::npos) space = words.size();
      const std::string word = words.substr(start, space - start);
      if (column > hang && column + 1 + word.size() > width) {
        text += line + "\n";
        line = std::string(hang, ' ');
        column = hang;
      } else if (column > hang) {
        line += ' ';
        ++column;
      }
      line += word;
      column += word.size();
      start = space + 1;
    }
    text += line + "\n";
  }
  return text;
}

TableWithSidecar::TableWithSidecar(fs::path table) : table_(std::move(table)) {}

void TableWithSidecar::Write(std::string_view text) {
  table_.Write(text);
  digest_.Add(text);
  for (const char c : text) lines_ += c == '\n';
}

void TableWithSidecar::Commit(nlohmann::ordered_json fields, std::span<const ColumnDoc> columns) {
  fields["table"] = path().filename().string();
  fields["rows"] = lines_ > 0 ? lines_ - 1 : 0;
  fields["digest"] = digest_.Hex();
  fields.erase("columns");
  // One column a line: a table of a few hundred columns stays a page a person can read.
  std::string text = fields.dump(1);
  text.resize(text.size() - 2);  // "\n}": the object goes on
  text += ",\n \"columns\": [";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const nlohmann::ordered_json column = {{"name", columns[i].name},
                                           {"unit", columns[i].unit},
                                           {"description", columns[i].description}};
    text += (i ? ",\n  " : "\n  ") + column.dump();
  }
  text += "\n ]\n}\n";
  // Written whole before the table is renamed: a sidecar that cannot be written leaves neither.
  AtomicFileWriter sidecar(SidecarPath(path()));
  sidecar.Write(text);
  table_.Commit();
  sidecar.Commit();
}

namespace {

// json_fields::Digest of a file's bytes, read in pieces (a track of an hour is 100 MB).
std::string FileDigest(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  json_fields::DigestBuilder digest;
  std::array<char, 1 << 16> buffer;
  while (in) {
    in.read(buffer.data(), buffer.size());
    digest.Add(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())));
  }
  if (in.bad()) throw std::runtime_error(path.string() + ": cannot read");
  return digest.Hex();
}

}  // namespace

std::optional<nlohmann::json> ReadSidecar(const fs::path& table, const char* format, int newest,
                                          std::string* notice) {
  const fs::path path = SidecarPath(table);
  std::error_code error;
  if (!fs::exists(path, error)) return std::nullopt;
  const std::string source = path.string();
  nlohmann::json j = json_fields::ParseFile(source);
  json_fields::CheckFormat(j, format, newest, source);
  const std::string digest =
      json_fields::String(json_fields::Field(j, "digest", source), source, "digest");
  if (digest != FileDigest(table)) {
    if (notice)
      *notice = source + " is not " + table.filename().string() +
                "'s sidecar any more (the table changed after it was written); ignored";
    return std::nullopt;
  }
  return j;
}

}  // namespace avp::io

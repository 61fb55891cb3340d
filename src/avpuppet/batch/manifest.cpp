#include "avpuppet/batch/manifest.h"

#include <cctype>
#include <map>
#include <optional>
#include <stdexcept>

#include "avpuppet/io/csv_reader.h"

namespace avp::batch {
namespace fs = std::filesystem;

namespace {

bool IsFileNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
}

}  // namespace

std::string FileNameOf(const std::string& speaker) {
  std::string out = speaker;
  for (char& c : out)
    if (!IsFileNameChar(c)) c = '_';
  if (out.empty() || out == "." || out == "..") out = "_" + out;
  return out;
}

Manifest ReadManifest(const fs::path& csv) {
  io::CsvReader reader(csv);
  const std::size_t path = reader.Column("path"), speaker = reader.Column("speaker");
  const std::optional<std::size_t> name = reader.FindColumn("name");
  Manifest manifest;
  manifest.file = csv;
  std::vector<std::size_t> label_columns;
  for (std::size_t c = 0; c < reader.header().size(); ++c) {
    if (c == path || c == speaker || (name && c == *name)) continue;
    label_columns.push_back(c);
    manifest.label_columns.emplace_back(reader.header()[c]);
  }
  std::vector<std::string> errors;
  std::map<std::string, int> names;  // name -> its first line
  const auto bad = [&](const std::string& message) {
    errors.push_back(reader.Error(message).what());
  };
  while (reader.Next()) {
    Recording r;
    r.line = static_cast<int>(reader.line());
    if (reader.Empty(path) || reader.Empty(speaker)) {
      bad(std::string("empty cell in column '") + (reader.Empty(path) ? "path" : "speaker") + "'");
      continue;
    }
    const fs::path given{std::string(reader.Cell(path))};
    r.path = given.is_absolute() ? given : csv.parent_path() / given;
    r.speaker = std::string(reader.Cell(speaker));
    r.name = name && !reader.Empty(*name) ? std::string(reader.Cell(*name)) : given.stem().string();
    for (std::size_t c : label_columns)
      r.labels.emplace_back(std::string(reader.header()[c]), std::string(reader.Cell(c)));
    std::error_code ec;
    if (!fs::is_regular_file(r.path, ec)) {
      bad("'" + r.path.string() + "' is not a file");
      continue;
    }
    bool name_ok = !r.name.empty() && r.name != "." && r.name != "..";
    for (char c : r.name) name_ok = name_ok && IsFileNameChar(c);
    if (!name_ok) {
      bad("name '" + r.name +
          "' names the outputs: use letters, digits, '_', '-' and '.' only (a 'name' column "
          "sets it)");
      continue;
    }
    const auto [first, inserted] = names.emplace(r.name, r.line);
    if (!inserted) {
      bad("name '" + r.name + "' is line " + std::to_string(first->second) +
          "'s too: two recordings would write the same outputs (a 'name' column tells them "
          "apart)");
      continue;
    }
    manifest.recordings.push_back(std::move(r));
  }
  if (!errors.empty()) {
    constexpr std::size_t kListed = 20;
    std::string message = csv.string() + ": " + std::to_string(errors.size()) +
                          (errors.size() == 1 ? " bad row" : " bad rows") + ", nothing done:";
    for (std::size_t i = 0; i < errors.size() && i < kListed; ++i) message += "\n" + errors[i];
    if (errors.size() > kListed)
      message += "\n... and " + std::to_string(errors.size() - kListed) + " more";
    throw std::runtime_error(message);
  }
  if (manifest.recordings.empty())
    throw std::runtime_error(csv.string() + ": no recordings listed");
  return manifest;
}

}  // namespace avp::batch

#include "avpuppet/stimuli/stimulus_list.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>

#include "avpuppet/io/csv_reader.h"

namespace avp::stimuli {
namespace fs = std::filesystem;

std::string Recording::Where() const { return list.string() + ":" + std::to_string(line); }

std::vector<Recording> ReadRecordingList(const fs::path& csv) {
  io::CsvReader reader(csv);
  const std::size_t video = reader.Column("video"), consonant = reader.Column("consonant"),
                    vowel = reader.Column("vowel"), item = reader.Column("item");
  const std::optional<std::size_t> speaker = reader.FindColumn("speaker");
  std::vector<Recording> out;
  std::set<std::string> items;
  while (reader.Next()) {
    Recording r;
    r.list = csv;
    r.line = static_cast<int>(reader.line());
    for (auto [column, name] :
         {std::pair{video, "video"}, {consonant, "consonant"}, {vowel, "vowel"}, {item, "item"}})
      if (reader.Empty(column))
        throw reader.Error(std::string("empty cell in column '") + name + "'");
    const fs::path given(reader.Cell(video));
    r.video = given.is_absolute() ? given : csv.parent_path() / given;
    r.consonant = reader.Cell(consonant);
    r.vowel = reader.Cell(vowel);
    r.item = reader.Cell(item);
    if (speaker) r.speaker = reader.Cell(*speaker);
    for (const std::string* label : {&r.consonant, &r.vowel, &r.item, &r.speaker})
      if (label->find_first_of(",\"\n\r") != std::string::npos)
        throw reader.Error("'" + *label + "': commas and quotes cannot go into the manifest");
    for (char c : r.item)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
        throw reader.Error("item '" + r.item +
                           "' names files: use letters, digits, '_', '-' and '.' only");
    if (!items.insert(r.item).second) throw reader.Error("item '" + r.item + "' appears twice");
    out.push_back(std::move(r));
  }
  if (out.empty()) throw std::runtime_error(csv.string() + ": no recordings listed");
  return out;
}

std::vector<Snr> ParseSnrList(std::string_view text) {
  std::vector<Snr> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t comma = text.find(',', pos);
    if (comma == std::string_view::npos) comma = text.size();
    std::string_view entry = text.substr(pos, comma - pos);
    while (!entry.empty() && entry.front() == ' ') entry.remove_prefix(1);
    while (!entry.empty() && entry.back() == ' ') entry.remove_suffix(1);
    pos = comma + 1;
    if (entry == "clear" || entry == "Clear") {
      out.push_back(std::nullopt);
      continue;
    }
    double value = 0.0;
    const char* end = entry.data() + entry.size();
    const auto [ptr, ec] = std::from_chars(entry.data(), end, value);
    if (entry.empty() || ec != std::errc() || ptr != end || !std::isfinite(value))
      throw std::invalid_argument("--snr: '" + std::string(entry) +
                                  "' is neither 'clear' nor a number of dB");
    out.push_back(value);
  }
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (out[i] == out[j])
        throw std::invalid_argument("--snr: '" + SnrName(out[i]) + "' is listed twice");
  return out;
}

std::string SnrName(const Snr& snr) {
  if (!snr) return "clear";
  char text[32];
  std::snprintf(text, sizeof text, "%g", *snr);
  return text;
}

}  // namespace avp::stimuli

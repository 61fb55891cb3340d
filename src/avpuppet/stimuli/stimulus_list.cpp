#include "avpuppet/stimuli/stimulus_list.h"

#include <cctype>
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

}  // namespace avp::stimuli

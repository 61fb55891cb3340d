#include "avpuppet/experiment/manifest.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <stdexcept>
#include <tuple>

#include "avpuppet/core/paths.h"
#include "avpuppet/io/csv_reader.h"

namespace avp::experiment {
namespace fs = std::filesystem;

Manifest ReadManifest(const fs::path& path, bool check_files) {
  io::CsvReader csv(path);
  const std::size_t c_file = csv.Column("file"), c_item = csv.Column("item"),
                    c_consonant = csv.Column("consonant"), c_vowel = csv.Column("vowel"),
                    c_modality = csv.Column("modality"), c_snr = csv.Column("snr_db"),
                    c_speaker = csv.Column("speaker");
  Manifest manifest{path.parent_path(), {}};
  std::set<std::tuple<Modality, std::string, std::string, std::string, Snr>> seen;
  while (csv.Next()) {
    Stimulus s{.file = std::string(csv.Cell(c_file)),
               .item = std::string(csv.Cell(c_item)),
               .consonant = std::string(csv.Cell(c_consonant)),
               .vowel = std::string(csv.Cell(c_vowel)),
               .speaker = std::string(csv.Cell(c_speaker))};
    for (std::size_t c : {c_file, c_item, c_consonant, c_vowel})
      if (csv.Empty(c)) throw csv.Error("empty " + std::string(csv.header()[c]));
    const std::optional<Modality> modality = ParseModality(csv.Cell(c_modality));
    if (!modality)
      throw csv.Error("modality must be " + std::string(kModalityChoices) + ", not '" +
                      std::string(csv.Cell(c_modality)) + "'");
    s.modality = *modality;
    // csv.Number throws "bad value" unless a finite number.
    if (!csv.Empty(c_snr)) s.snr = Snr(csv.Number(c_snr));
    const fs::path file(s.file);
    if (!StaysInsideFolder(file))
      throw csv.Error("file '" + s.file + "' is not inside the manifest's folder");
    if (check_files && !fs::is_regular_file(manifest.dir / file))
      throw csv.Error("no such file " + (manifest.dir / file).string());
    if (!seen.emplace(s.modality, s.vowel, s.consonant, s.item, s.snr).second)
      throw csv.Error("a second stimulus for " + std::string(ModalityName(s.modality)) + " " +
                      s.item + " at snr '" + SnrCell(s.snr) + "'");
    manifest.stimuli.push_back(std::move(s));
  }
  if (manifest.stimuli.empty()) throw std::runtime_error(path.string() + ": no stimuli");
  return manifest;
}

std::vector<std::string> ConsonantsOf(const std::vector<Stimulus>& stimuli,
                                      std::string_view vowel) {
  std::set<std::string> consonants;
  for (const Stimulus& s : stimuli)
    if (s.vowel == vowel) consonants.insert(s.consonant);
  return {consonants.begin(), consonants.end()};
}

std::vector<std::string> VowelsOf(const std::vector<Stimulus>& stimuli) {
  std::set<std::string> vowels;
  for (const Stimulus& s : stimuli) vowels.insert(s.vowel);
  return {vowels.begin(), vowels.end()};
}

std::string ChoiceLabel(std::string_view vowel, std::string_view consonant) {
  std::string upper(consonant);
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return "/" + std::string(vowel) + upper + std::string(vowel) + "/";
}

}  // namespace avp::experiment

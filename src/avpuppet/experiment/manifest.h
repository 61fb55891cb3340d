// The stimulus manifest (manifest.csv, written by `avpuppet stimuli`): one row per stimulus
// video with its conditions, columns file,item,consonant,vowel,modality,snr_db,speaker.
// `file` is relative to the manifest's folder; snr_db is empty for Clear (no noise).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "avpuppet/core/conditions.h"

namespace avp::experiment {

struct Stimulus {
  std::string file;       // relative to the manifest's folder, inside it
  std::string item;       // the recording's id, e.g. aba_1
  std::string consonant;  // e.g. b
  std::string vowel;      // e.g. a
  Modality modality = Modality::kHAO;
  Snr snr;              // the manifest's snr_db: empty for Clear
  std::string speaker;  // may be empty

  bool operator==(const Stimulus&) const = default;
};

struct Manifest {
  std::filesystem::path dir;  // the manifest's folder: files are relative to it
  std::vector<Stimulus> stimuli;
};

// Reads and checks a manifest: every column present, a known modality, a number or nothing
// in snr_db, a non-empty item/consonant/vowel, a relative file path without "..", and no
// (modality, vowel, consonant, item, snr) twice. With `check_files`, every file must exist.
// Throws std::runtime_error "<file>:<line>: ..." on the first problem.
Manifest ReadManifest(const std::filesystem::path& path, bool check_files = true);

// The response alternatives of a vowel context: the consonants the manifest has for it, in a
// constant (sorted) order, as the paper kept the buttons in place within a block.
std::vector<std::string> ConsonantsOf(const std::vector<Stimulus>& stimuli, std::string_view vowel);
// The vowels of the manifest, sorted.
std::vector<std::string> VowelsOf(const std::vector<Stimulus>& stimuli);
// A button's label: vowel, consonant in capitals, vowel, between slashes ("/aBa/").
std::string ChoiceLabel(std::string_view vowel, std::string_view consonant);

}  // namespace avp::experiment

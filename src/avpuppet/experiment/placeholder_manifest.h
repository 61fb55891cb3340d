// A full-factorial manifest.csv with placeholder video files (bytes that name the stimulus: the
// server serves them as they are, so a test can tell which was sent), for the server's tests
// and for loading it without real stimuli (`avpuppet bench experiment`).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace avp::experiment {

struct PlaceholderDesign {
  std::vector<std::string> vowels = {"a", "i"};
  std::vector<std::string> consonants = {"b", "d"};
  std::vector<std::string> items = {"1"};  // item ids are VOWEL CONSONANT VOWEL _ this
  std::vector<std::string> snrs = {""};    // "" for Clear
  std::vector<std::string> modalities = {"HAO", "HAV", "AAO", "AAV"};
  // Each file is padded to at least this size (0: the name alone), as big as a real stimulus.
  std::size_t file_bytes = 0;
};

// Writes `dir`/manifest.csv and `dir`/videos/*.mp4; returns the manifest's path.
std::filesystem::path WritePlaceholderManifest(const std::filesystem::path& dir,
                                               const PlaceholderDesign& design = {});

}  // namespace avp::experiment

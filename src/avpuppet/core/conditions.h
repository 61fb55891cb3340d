// The experimental conditions of the identification experiment (Gibert et al. 2013, section
// 4.1.2), one vocabulary for stimuli, experiment and analysis: who is seen and whether the face
// is shown (`Modality`), and the noise level (`Snr`). The text forms here are the ones the files
// carry (manifest.csv, answers.csv, stimuli.json, the reports).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace avp {

// H/A = human/avatar, AO/AV = auditory-only / auditory-visual. The enum order (HAO, HAV, AAO,
// AAV) is the order of the paper's tables and of the analysis reports.
enum class Modality { kHAO, kHAV, kAAO, kAAV };
inline constexpr int kModalityCount = 4;
inline constexpr std::array<Modality, kModalityCount> kAllModalities = {
    Modality::kHAO, Modality::kHAV, Modality::kAAO, Modality::kAAV};
// "HAO", "HAV", "AAO" or "AAV".
std::string_view ModalityName(Modality m);
// The inverse of ModalityName (case-sensitive); nullopt for anything else.
std::optional<Modality> ParseModality(std::string_view name);
// "HAO, HAV, AAO or AAV", for messages.
inline constexpr std::string_view kModalityChoices = "HAO, HAV, AAO or AAV";

// A noise level: `db` nullopt is Clear (no noise), else the signal-to-noise ratio in dB on the
// speech part. Ordered from Clear to the lowest SNR, the order of the paper's tables and
// Figure 8.
// It reads like std::optional<double> (`if (snr)`, `*snr`) where code only asks for the dB.
struct Snr {
  std::optional<double> db;

  constexpr Snr() = default;
  constexpr Snr(std::nullopt_t) {}                                    // Clear
  constexpr Snr(double snr_db) : db(snr_db == 0.0 ? 0.0 : snr_db) {}  // in dB; no "-0 dB"

  bool clear() const { return !db.has_value(); }
  explicit operator bool() const { return db.has_value(); }
  double operator*() const { return *db; }  // requires: not clear()
  friend bool operator==(const Snr&, const Snr&) = default;
  friend bool operator<(const Snr& a, const Snr& b) {
    if (a.db.has_value() != b.db.has_value()) return !a.db.has_value();
    return a.db.has_value() && *a.db > *b.db;
  }
};
// The number as the files write it (shortest text that reads back exactly: "-6", "-12.5"), ""
// for Clear: manifest.csv's and answers.csv's snr_db cells.
std::string SnrCell(const Snr& snr);
// "clear" or SnrCell: a condition's name in seeds and file names.
std::string SnrName(const Snr& snr);
// "Clear" or e.g. "-6 dB": the reports' label.
std::string SnrLabel(const Snr& snr);
// An snr_db cell: "" is Clear, else a finite number; nullopt for anything else.
std::optional<Snr> ParseSnrCell(std::string_view text);
// "clear,-6,-12,-18" (entries trimmed of spaces, "clear" or "Clear" for no noise) -> {Clear,
// -6, -12, -18}. Throws std::invalid_argument "--snr: ..." naming a bad or repeated entry.
std::vector<Snr> ParseSnrList(std::string_view text);

}  // namespace avp

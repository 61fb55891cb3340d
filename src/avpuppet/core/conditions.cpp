#include "avpuppet/core/conditions.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace avp {
namespace {

constexpr std::string_view kModalityNames[kModalityCount] = {"HAO", "HAV", "AAO", "AAV"};

std::string_view Trimmed(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

}  // namespace

std::string_view ModalityName(Modality m) { return kModalityNames[static_cast<int>(m)]; }

std::optional<Modality> ParseModality(std::string_view name) {
  for (int i = 0; i < kModalityCount; ++i)
    if (kModalityNames[i] == name) return static_cast<Modality>(i);
  return std::nullopt;
}

std::string SnrCell(const Snr& snr) {
  if (!snr.db) return "";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, *snr.db);
  return std::string(buf, r.ptr);
}

std::string SnrName(const Snr& snr) { return snr.db ? SnrCell(snr) : "clear"; }

std::string SnrLabel(const Snr& snr) { return snr.db ? SnrCell(snr) + " dB" : "Clear"; }

std::optional<Snr> ParseSnrCell(std::string_view text) {
  if (text.empty()) return Snr{};
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return Snr(value);
}

std::vector<Snr> ParseSnrList(std::string_view text) {
  std::vector<Snr> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t comma = text.find(',', pos);
    if (comma == std::string_view::npos) comma = text.size();
    const std::string_view entry = Trimmed(text.substr(pos, comma - pos));
    pos = comma + 1;
    if (entry == "clear" || entry == "Clear") {
      out.push_back(Snr{});
      continue;
    }
    const std::optional<Snr> snr = entry.empty() ? std::nullopt : ParseSnrCell(entry);
    if (!snr)
      throw std::invalid_argument("--snr: '" + std::string(entry) +
                                  "' is neither 'clear' nor a number of dB");
    out.push_back(*snr);
  }
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (out[i] == out[j])
        throw std::invalid_argument("--snr: '" + SnrName(out[i]) + "' is listed twice");
  return out;
}

}  // namespace avp

// Private helpers shared by the io readers and writers: locale-independent number text and
// whole-file reads. Not part of the io stage's interface.
#pragma once

#include <charconv>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

#include "avpuppet/core/message_text.h"

namespace avp::io::internal {

using ::avp::AppendEscaped;
using ::avp::OneLine;

// std::to_chars and std::from_chars never consult the C locale, unlike printf/strtod, so a
// process running under e.g. de_DE never writes or expects "12,5".
inline void AppendFixed(std::string& out, double value, int decimals) {
  char buf[64];
  auto result = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::fixed, decimals);
  if (result.ec != std::errc()) {
    // Only magnitudes beyond ~1e60 do not fit in fixed notation; shortest form still reads back.
    result = std::to_chars(buf, buf + sizeof buf, value);
  }
  out.append(buf, result.ptr);
}

inline void AppendInt(std::string& out, long long value) {
  char buf[24];
  const auto result = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, result.ptr);
}

// `text` between single quotes for a one-line message: control bytes, quotes and backslashes
// escaped, at most `limit` bytes of it shown (then "...").
inline std::string Quoted(std::string_view text, std::size_t limit = 60) {
  std::string out = "'";
  AppendEscaped(out, text, limit, true);
  return out + "'";
}

inline std::string_view Trim(std::string_view s) {
  constexpr std::string_view kSpace = " \t\r\n";
  const std::size_t first = s.find_first_not_of(kSpace);
  if (first == std::string_view::npos) return {};
  const std::size_t last = s.find_last_not_of(kSpace);
  return s.substr(first, last - first + 1);
}

// The whole of `s` must be the number: "1.5x" and "" are rejected, not truncated.
inline std::optional<double> ParseDouble(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size() || s.empty()) return std::nullopt;
  return value;
}

inline std::optional<long long> ParseInt(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long long value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc() || ptr != s.data() + s.size() || s.empty()) return std::nullopt;
  return value;
}

// Reads a whole file. Throws std::runtime_error naming the file when it cannot be read.
std::string ReadFileText(const std::filesystem::path& path);

// "<path>:<line>: <message>", the form compilers use, so editors can jump to it; control bytes
// in `message` are escaped (OneLine).
std::string AtLine(const std::filesystem::path& path, std::size_t line, std::string_view message);

}  // namespace avp::io::internal

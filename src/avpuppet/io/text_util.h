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

namespace avp::io::internal {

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
// escaped (\r, \n, \t, \xNN), at most `limit` bytes of it shown (then "...").
inline std::string Quoted(std::string_view text, std::size_t limit = 60) {
  constexpr char kHex[] = "0123456789abcdef";
  std::string out = "'";
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i == limit) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\\' || c == '\'') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c < 0x20 || c == 0x7f) {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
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

// "<path>:<line>: <message>", the form compilers use, so editors can jump to it.
std::string AtLine(const std::filesystem::path& path, std::size_t line, std::string_view message);

}  // namespace avp::io::internal

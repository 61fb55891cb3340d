#include "avpuppet/io/grid_align.h"

#include <stdexcept>
#include <string_view>

#include "avpuppet/io/text_util.h"

namespace avp::io {

std::vector<AlignedWord> ReadGridAlign(const std::filesystem::path& path) {
  constexpr double kUnitsPerSecond = 25000.0;
  const std::string text = internal::ReadFileText(path);
  std::vector<AlignedWord> words;
  std::size_t pos = 0, line_number = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string_view line = internal::Trim(std::string_view(text).substr(pos, end - pos));
    pos = end + 1;
    ++line_number;
    if (line.empty()) continue;
    const std::size_t a = line.find_first_of(" \t");
    const std::size_t b = a == std::string_view::npos ? a : line.find_first_not_of(" \t", a);
    const std::size_t c = b == std::string_view::npos ? b : line.find_first_of(" \t", b);
    if (c == std::string_view::npos)
      throw std::runtime_error(internal::AtLine(
          path, line_number, "expected 'start end word', got " + internal::Quoted(line)));
    const auto start = internal::ParseInt(line.substr(0, a));
    const auto stop = internal::ParseInt(line.substr(b, c - b));
    const std::string_view word = internal::Trim(line.substr(c));
    if (!start || !stop || *stop < *start || word.empty() ||
        word.find_first_of(" \t") != std::string_view::npos)
      throw std::runtime_error(internal::AtLine(
          path, line_number, "expected 'start end word', got " + internal::Quoted(line)));
    if (!words.empty() && *start * 1.0 / kUnitsPerSecond < words.back().end_s - 1e-9)
      throw std::runtime_error(
          internal::AtLine(path, line_number, "word starts before the previous one ends"));
    words.push_back({*start / kUnitsPerSecond, *stop / kUnitsPerSecond, std::string(word)});
  }
  if (words.empty()) throw std::runtime_error(path.string() + ": empty alignment");
  return words;
}

}  // namespace avp::io

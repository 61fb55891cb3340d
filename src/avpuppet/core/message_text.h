// One-line messages: text from a file or another library's error (which may echo the file's
// bytes) made safe to print as one line of an error message.
#pragma once

#include <cstddef>
#include <exception>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>

namespace avp {

// Appends `text` to `out` for a one-line message: control bytes escaped (\r, \n, \t, \xNN), and
// with `quotes` also single quotes and backslashes; at most `limit` bytes of it (then "...").
inline void AppendEscaped(std::string& out, std::string_view text, std::size_t limit, bool quotes) {
  constexpr char kHex[] = "0123456789abcdef";
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i == limit) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    if (quotes && (c == '\\' || c == '\'')) {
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
}

// Another library's message (a parser's, which may echo the file's bytes) made one line:
// trailing spaces and newlines dropped, control bytes escaped, at most `limit` bytes.
inline std::string OneLine(std::string_view text, std::size_t limit = 300) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ' || text.back() == '\r'))
    text.remove_suffix(1);
  std::string out;
  AppendEscaped(out, text, limit, false);
  return out;
}

// Runs `read` (a file's parser) and returns what it returns. Whatever std::exception it throws
// comes out as a std::runtime_error whose message is one line that names `file`: "<file>: "
// is put in front of a message that does not name it already (the JSON library's own, say).
// std::bad_alloc and std::length_error pass unchanged: they mean a size taken from the file
// unchecked, which the parser must refuse itself.
template <typename Read>
auto WithFileErrors(const std::filesystem::path& file, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::length_error&) {
    throw;
  } catch (const std::exception& e) {
    const std::string message = OneLine(e.what(), 600);
    const std::string name = file.filename().string();
    if (!name.empty() && message.find(name) != std::string::npos) throw std::runtime_error(message);
    throw std::runtime_error(OneLine(file.string()) + ": " + message);
  }
}

}  // namespace avp

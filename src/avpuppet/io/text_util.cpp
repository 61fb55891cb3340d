#include "avpuppet/io/text_util.h"

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace avp::io::internal {

namespace fs = std::filesystem;

std::string ReadFileText(const fs::path& path) {
  std::error_code ec;
  // An ifstream happily "opens" a folder on Linux and then reads nothing; say what is wrong.
  if (fs::is_directory(path, ec)) {
    throw std::runtime_error(path.string() + ": is a folder, not a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open file for reading");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path.string() + ": read error");
  return std::move(text).str();
}

std::string AtLine(const fs::path& path, std::size_t line, std::string_view message) {
  std::string out = path.string();
  out += ':';
  AppendInt(out, static_cast<long long>(line));
  out += ": ";
  // The messages quote cells and tokens: whatever bytes the file holds, the error stays one
  // printable line.
  AppendEscaped(out, message, 600, false);
  return out;
}

}  // namespace avp::io::internal

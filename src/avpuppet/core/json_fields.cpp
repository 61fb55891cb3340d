#include "avpuppet/core/json_fields.h"

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "avpuppet/core/message_text.h"

namespace avp::json_fields {

std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path.string(), "cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) Fail(path.string(), "cannot read");
  return text.str();
}

json ParseFile(const std::string& path) { return ParseText(ReadText(path), path); }

json ParseText(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for a number like 1e400
    Fail(source, "not valid JSON (" + OneLine(e.what()) + ")");
  }
}

void CheckFormat(const json& j, const char* format, int newest, const std::string& source) {
  if (!j.is_object() || !j.contains("format") || j["format"] != format)
    Fail(source, std::string("not an ") + format + " file");
  const int version = Integer(Field(j, "version", source), source, "version");
  if (version < 1 || version > newest)
    Fail(source, "version " + std::to_string(version) +
                     " is not supported (newest: " + std::to_string(newest) + ")");
}

std::string Digest(const std::string& text) {
  DigestBuilder digest;
  digest.Add(text);
  return digest.Hex();
}

void DigestBuilder::Add(std::string_view piece) {
  for (unsigned char c : piece) state_ = (state_ ^ c) * 1099511628211ull;
}

std::string DigestBuilder::Hex() const {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(state_));
  return hex;
}

}  // namespace avp::json_fields

// Checked reads of JSON fields for avpuppet's own JSON files (selections, annotations, models,
// landmark reviews). Every failure is a std::runtime_error "SOURCE: message", SOURCE being the
// file (and item) the value came from.
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace avp::json_fields {

using nlohmann::json;

[[noreturn]] inline void Fail(const std::string& source, const std::string& message) {
  throw std::runtime_error(source + ": " + message);
}

inline const json& Field(const json& object, const char* name, const std::string& source) {
  if (!object.is_object() || !object.contains(name)) Fail(source, std::string("missing ") + name);
  return object.at(name);
}

inline double Number(const json& value, const std::string& source, const std::string& field) {
  if (!value.is_number()) Fail(source, field + " must be a number");
  const double x = value.get<double>();
  if (!std::isfinite(x)) Fail(source, field + " is not finite");
  return x;
}

inline int Integer(const json& value, const std::string& source, const std::string& field) {
  if (!value.is_number_integer()) Fail(source, field + " must be an integer");
  return value.get<int>();
}

inline std::string String(const json& value, const std::string& source, const std::string& field) {
  if (!value.is_string()) Fail(source, field + " must be a string");
  return value.get<std::string>();
}

// A whole file as text; a missing or unreadable file is a one-line error.
std::string ReadText(const std::filesystem::path& path);

// Parses a whole file; a missing file or bad JSON is a one-line error.
json ParseFile(const std::string& path);
// Parses text read from `source`; bad JSON is a one-line error.
json ParseText(const std::string& text, const std::string& source);

// Checks "format" and "version" (<= newest).
void CheckFormat(const json& j, const char* format, int newest, const std::string& source);

// A short content digest (FNV-1a, 64 bit, as 16 hex digits): ties a file of labels to the
// exact file it labels.
std::string Digest(const std::string& text);

// Digest's value of text that comes in pieces (a table streamed to disk, a file read in
// chunks): Add() every piece in order, then Hex() equals Digest() of them joined.
class DigestBuilder {
 public:
  void Add(std::string_view piece);
  std::string Hex() const;

 private:
  std::uint64_t state_ = 1469598103934665603ull;  // FNV-1a's offset basis
};

}  // namespace avp::json_fields

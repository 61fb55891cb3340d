// Checked reads of JSON fields for the appearance stage's files (internal). Every failure is a
// std::runtime_error "SOURCE: message".
#pragma once

#include <nlohmann/json.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

#include "avpuppet/appearance/features.h"

namespace avp::appearance::json_fields {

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

// Parses a whole file; a missing file or bad JSON is a one-line error.
json ParseFile(const std::string& path);

// Checks "format" and "version" (<= newest).
void CheckFormat(const json& j, const char* format, int newest, const std::string& source);

}  // namespace avp::appearance::json_fields

namespace avp::appearance {
// The feature options as stored in selection and model files.
nlohmann::json FeatureOptionsToJson(const FeatureOptions& options);
FeatureOptions FeatureOptionsFromJson(const nlohmann::json& j, const std::string& source);
}  // namespace avp::appearance

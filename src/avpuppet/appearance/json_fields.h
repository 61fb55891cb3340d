// The appearance stage's JSON helpers (internal): core's checked field reads, and the feature
// options as its files store them.
#pragma once

#include <nlohmann/json.hpp>

#include "avpuppet/appearance/features.h"
#include "avpuppet/core/json_fields.h"

namespace avp::appearance {
namespace json_fields = avp::json_fields;

// The feature options as stored in selection and model files.
nlohmann::json FeatureOptionsToJson(const FeatureOptions& options);
FeatureOptions FeatureOptionsFromJson(const nlohmann::json& j, const std::string& source);
}  // namespace avp::appearance

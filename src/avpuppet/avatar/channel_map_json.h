// A ChannelMap as JSON, {"gain": .., "offset": .., "min": .., "max": ..}: the one reader and
// writer of the mapping file's channels (controls.cpp's parameter channels, face_mapping.cpp's
// face-state channels). Private to the avatar library.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "avpuppet/avatar/controls.h"

namespace avp::avatar::internal {

// Overrides the fields `object` has. `what` names the file, `field` the object in messages
// ("jaw1", "face_state.jaw_open"). Throws std::runtime_error ("<what>: <field>.gain must be a
// finite number", "...: unknown field <field>.x", "...: <field>.min is above its max", "...:
// <field> must be an object").
void ReadChannelMap(const nlohmann::json& object, const std::string& what, const std::string& field,
                    ChannelMap& channel);
nlohmann::json ChannelMapJson(const ChannelMap& channel);

}  // namespace avp::avatar::internal

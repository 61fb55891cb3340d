// The current time as ISO 8601 UTC text, second resolution: "2026-12-19T21:30:00Z". What
// model and prior files record as "created" and the experiment database as answer times.
#pragma once

#include <string>

namespace avp {

std::string UtcNow();

}  // namespace avp

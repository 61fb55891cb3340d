// Test-only: a small synthetic selection folder for the annotation server's tests, so they need
// no video and no landmark model. Four items in this order:
//   eye_l-000  (landmark eyelid 0.15, pre-filled label from the landmarks)
//   eye_r-001  (landmark eyelid 0.60, pre-filled label from the landmarks)
//   mouth-002, mouth-003  (no label)
// with drawn crops (an eye with its lid part-way down, a mouth with the tongue showing).
#pragma once

#include <filesystem>

#include "avpuppet/appearance/selection_file.h"

namespace avp::annotate::testing {

// Writes selection.json, annotations.json and crops/*.png into `dir` (created if needed) and
// returns the selection as written (with its digest).
appearance::Selection WriteFixtureSelection(const std::filesystem::path& dir);

}  // namespace avp::annotate::testing

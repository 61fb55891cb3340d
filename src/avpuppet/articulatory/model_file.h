// The articulatory model file: JSON, versioned, self-describing.
//
//   {"format": "avpuppet-articulatory-model", "version": 1,
//    "speaker": ..., "trained_on": {"inputs": [...], "frames": N, "frames_rejected": K,
//                                  "created": "..."},
//    "landmark_scheme": "ibug68", "head_units": "...", "stable_points": [...],
//    "mean": [[x, y] x 68],
//    "parameters": [{"name": "jaw1", "points": [...], "loading": [[dx, dy] x 68],
//                    "variance_share": ...}, ...],
//    "rotations": [{"name": "head_yaw", "points": [27..30], "loading": ..., ...}, ...],
//    "variance": {"total": ..., "residual_share": ..., "residual_components": [...]}}
//
// Numbers are written with enough digits to read back bit for bit.
#pragma once

#include <filesystem>
#include <string>

#include "avpuppet/articulatory/articulatory_model.h"

namespace avp::articulatory {

std::string ModelToJson(const ArticulatoryModel& model);
// Throws std::runtime_error naming `source` and the offending field on malformed input, another
// format or version, a different landmark scheme or parameter list, or non-finite numbers.
ArticulatoryModel ModelFromJson(const std::string& text, const std::string& source = "model");

// Written through a temporary file and a rename.
void SaveModel(const std::filesystem::path& path, const ArticulatoryModel& model);
ArticulatoryModel LoadModel(const std::filesystem::path& path);

// The variance report as text lines (one per parameter, the residual, its components), the
// form train-model prints.
std::string FormatVarianceReport(const ArticulatoryModel& model);

}  // namespace avp::articulatory

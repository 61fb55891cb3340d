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
#include "avpuppet/articulatory/generic_prior.h"

namespace avp::articulatory {

std::string ModelToJson(const ArticulatoryModel& model);
// Throws std::runtime_error naming `source` and the offending field on malformed input, another
// format or version, a different landmark scheme or parameter list, or non-finite numbers.
ArticulatoryModel ModelFromJson(const std::string& text, const std::string& source = "model");

// Written through a temporary file and a rename.
void SaveModel(const std::filesystem::path& path, const ArticulatoryModel& model);
ArticulatoryModel LoadModel(const std::filesystem::path& path);

// The generic prior's file (generic_prior.h): JSON,
//   {"format": "avpuppet-generic-prior", "version": 1, "landmark_scheme": "ibug68",
//    "stable_points": [...], "strength_frames": s, "rebuild": "avpuppet train-prior ...",
//    "created": "...", "talkers": [{"name": ..., "inputs": [...], "frames": N}, ...],
//    "mean": [[x, y] x 68], "covariance_upper": [136 rows: row r holds columns r..135]}
// with the same errors as the model file's.
std::string PriorToJson(const GenericPrior& prior);
GenericPrior PriorFromJson(const std::string& text, const std::string& source = "prior");
void SavePrior(const std::filesystem::path& path, const GenericPrior& prior);
GenericPrior LoadPrior(const std::filesystem::path& path);
// Whether `path` is a prior file rather than a speaker's model: its "format" says so. False for
// anything unreadable (LoadModel then gives the error).
bool IsPriorFile(const std::filesystem::path& path);

// The variance report as text lines (one per parameter, the residual, its components), the
// form train-model prints.
std::string FormatVarianceReport(const ArticulatoryModel& model);

}  // namespace avp::articulatory

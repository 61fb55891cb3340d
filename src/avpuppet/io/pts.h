// iBUG .pts landmark files (the 300-W format):
//   version: 1
//   n_points: 68
//   {
//   x y        (68 lines, 1-based pixel coordinates: the Matlab convention)
//   }
// avpuppet works in 0-based pixels: ReadPts subtracts 1, WritePts adds 1.
#pragma once

#include <filesystem>
#include <vector>

#include "avpuppet/core/types.h"

namespace avp::io {

// Reads every point of a .pts file, converted to 0-based pixels. Throws std::runtime_error
// naming the file and line on a missing file or malformed content.
std::vector<Point2> ReadPtsPoints(const std::filesystem::path& path);

// Reads a 68-point .pts file. Throws std::runtime_error (naming the file) if the file does not
// hold exactly 68 points.
Shape68 ReadPts(const std::filesystem::path& path);

// Writes a 68-point .pts file (1-based), atomically: to a temporary name, then renamed.
void WritePts(const std::filesystem::path& path, const Shape68& shape);

}  // namespace avp::io

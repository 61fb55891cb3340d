// dlib imglab XML datasets (<dataset><images><image file=...><box top left width height>
// <part name="00" x y/>...</box></image>...), as written by dlib's imglab tool and used to
// train dlib shape predictors. Coordinates in these files are 0-based pixels.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/core/types.h"

namespace avp::io {

struct ImglabFace {
  Box box;
  // Present when the box has exactly 68 parts named 0..67 (any zero padding); points absent
  // from the file are not invented.
  std::optional<Shape68> landmarks;
};

struct ImglabImage {
  std::filesystem::path file;  // resolved relative to the XML file's folder
  // Boxes marked ignore='1' (detector "don't care" regions) are not faces and are skipped.
  std::vector<ImglabFace> faces;
};

// Reads an imglab XML file. Throws std::runtime_error naming the file on a missing file or a
// parse error.
std::vector<ImglabImage> ReadImglabXml(const std::filesystem::path& path);

}  // namespace avp::io

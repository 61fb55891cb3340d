// DeepLabCut's labelled-data table (CollectedData_<scorer>.csv), the format lip and tongue
// labelling projects in speech research share: three header rows (scorer; bodyparts, each named
// twice; coords x, y) and one row per image: its path, then x, y per body part. Empty cells
// mean the part was not labelled in that image.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "avpuppet/core/types.h"

namespace avp::io {

struct DeepLabCutRow {
  std::string image;                         // as written, with '\' turned into '/'
  std::vector<std::optional<Point2>> parts;  // in body-part order
};

struct DeepLabCutTable {
  std::vector<std::string> bodyparts;
  std::vector<DeepLabCutRow> rows;
  // The index of a body part; throws std::runtime_error naming the table if it is absent.
  std::size_t Part(const std::string& name) const;
  std::filesystem::path path;
};

// Throws std::runtime_error "file:line: ..." for a table that is not in this layout, a half
// labelled point (x without y) or a non-numeric cell.
DeepLabCutTable ReadDeepLabCutCsv(const std::filesystem::path& path);

}  // namespace avp::io

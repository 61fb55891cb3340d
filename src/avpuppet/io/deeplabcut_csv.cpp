#include "avpuppet/io/deeplabcut_csv.h"

#include <algorithm>
#include <stdexcept>

#include "avpuppet/io/csv_reader.h"

namespace avp::io {

std::size_t DeepLabCutTable::Part(const std::string& name) const {
  const auto it = std::find(bodyparts.begin(), bodyparts.end(), name);
  if (it == bodyparts.end())
    throw std::runtime_error(path.string() + ": no body part '" + name + "'");
  return static_cast<std::size_t>(it - bodyparts.begin());
}

DeepLabCutTable ReadDeepLabCutCsv(const std::filesystem::path& path) {
  CsvReader csv(path);  // the scorer row is the reader's header
  const std::size_t cells = csv.header().size();
  if (cells < 3 || cells % 2 != 1 || csv.header()[0] != "scorer")
    throw std::runtime_error(path.string() +
                             ": not a DeepLabCut table (expected 'scorer' and x, y pairs)");
  DeepLabCutTable table;
  table.path = path;
  if (!csv.Next() || csv.Cell(0) != "bodyparts") throw csv.Error("expected the 'bodyparts' row");
  for (std::size_t c = 1; c < cells; c += 2) {
    if (csv.Cell(c) != csv.Cell(c + 1))
      throw csv.Error("each body part must name an x and a y column");
    table.bodyparts.emplace_back(csv.Cell(c));
  }
  if (!csv.Next() || csv.Cell(0) != "coords") throw csv.Error("expected the 'coords' row");
  for (std::size_t c = 1; c < cells; c += 2)
    if (csv.Cell(c) != "x" || csv.Cell(c + 1) != "y") throw csv.Error("coords must alternate x, y");
  while (csv.Next()) {
    DeepLabCutRow row;
    row.image = std::string(csv.Cell(0));
    std::replace(row.image.begin(), row.image.end(), '\\', '/');
    for (std::size_t c = 1; c < cells; c += 2) {
      if (csv.Empty(c) != csv.Empty(c + 1)) throw csv.Error("a point with only one coordinate");
      if (csv.Empty(c))
        row.parts.emplace_back();
      else
        row.parts.push_back(Point2{csv.Number(c), csv.Number(c + 1)});
    }
    table.rows.push_back(std::move(row));
  }
  return table;
}

}  // namespace avp::io

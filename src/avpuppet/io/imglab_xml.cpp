#include "avpuppet/io/imglab_xml.h"

#include <dlib/data_io/image_dataset_metadata.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstddef>
#include <exception>
#include <optional>
#include <stdexcept>
#include <string>

#include "avpuppet/io/text_util.h"

namespace avp::io {

namespace fs = std::filesystem;
namespace meta = dlib::image_dataset_metadata;

namespace {

// Part names are decimal indices; imglab zero-pads them ("07") but other writers may not.
std::optional<int> PartIndex(const std::string& name) {
  int index = -1;
  const char* end = name.data() + name.size();
  const auto [ptr, ec] = std::from_chars(name.data(), end, index);
  if (ec != std::errc() || ptr != end || index < 0 || index >= kLandmarkCount) return std::nullopt;
  return index;
}

std::optional<Shape68> Landmarks(const meta::box& box) {
  if (box.parts.size() != static_cast<std::size_t>(kLandmarkCount)) return std::nullopt;
  Shape68 shape;
  std::array<bool, kLandmarkCount> seen{};
  for (const auto& [name, point] : box.parts) {
    const std::optional<int> index = PartIndex(name);
    // "7" and "07" in one box would leave an index unfilled; treat that as no landmarks.
    if (!index || seen[static_cast<std::size_t>(*index)]) return std::nullopt;
    seen[static_cast<std::size_t>(*index)] = true;
    shape[*index] = {static_cast<double>(point.x()), static_cast<double>(point.y())};
  }
  return shape;
}

}  // namespace

std::vector<ImglabImage> ReadImglabXml(const fs::path& path) {
  std::error_code ec;
  // dlib reports a missing file as a generic parse failure; say plainly what is wrong.
  if (!fs::is_regular_file(path, ec)) {
    throw std::runtime_error(path.string() + ": no such imglab XML file");
  }
  // dlib's XML parser reads past the end of a processing instruction with nothing in it,
  // "<?>" (found by the imglab_xml fuzzer): such a file is refused before dlib sees it.
  const std::string text = internal::ReadFileText(path);
  if (const std::size_t at = text.find("<?>"); at != std::string::npos) {
    const auto line = 1 + std::count(text.begin(), text.begin() + std::ptrdiff_t(at), '\n');
    throw std::runtime_error(internal::AtLine(path, std::size_t(line),
                                              "cannot parse imglab XML: '<?>' is not a "
                                              "processing instruction"));
  }
  meta::dataset dataset;
  try {
    meta::load_image_dataset_metadata(dataset, path.string());
  } catch (const std::exception& e) {
    throw std::runtime_error(path.string() +
                             ": cannot parse imglab XML: " + internal::OneLine(e.what()));
  }

  const fs::path folder = path.parent_path();
  std::vector<ImglabImage> images;
  images.reserve(dataset.images.size());
  for (const meta::image& image : dataset.images) {
    ImglabImage& out = images.emplace_back();
    out.file = folder / image.filename;
    for (const meta::box& box : image.boxes) {
      // Ignore boxes mark regions a detector must neither find nor miss; they are not faces.
      if (box.ignore) continue;
      // dlib rectangles are inclusive (right = left + width - 1); width() undoes that.
      out.faces.push_back(
          {Box{static_cast<double>(box.rect.left()), static_cast<double>(box.rect.top()),
               static_cast<double>(box.rect.width()), static_cast<double>(box.rect.height())},
           Landmarks(box)});
    }
  }
  return images;
}

}  // namespace avp::io

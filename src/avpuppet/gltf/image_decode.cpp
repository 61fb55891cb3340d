#include "avpuppet/gltf/image_decode.h"

#include <stb_image.h>

#include <cstddef>
#include <limits>

namespace avp::gltf {

bool DecodeImage(const unsigned char* bytes, std::uint64_t size, int* width, int* height,
                 std::vector<std::uint8_t>* rgba, std::string* error) {
  if (size > static_cast<std::uint64_t>(std::numeric_limits<int>::max())) {
    *error = "encoded image larger than 2 GB";
    return false;
  }
  int w = 0, h = 0, channels = 0;
  // Read the header first: a 16384 x 16384 texture is already more than any face needs.
  if (!stbi_info_from_memory(bytes, static_cast<int>(size), &w, &h, &channels)) {
    *error = stbi_failure_reason() != nullptr ? stbi_failure_reason() : "unknown format";
    return false;
  }
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384) {
    *error = "implausible size " + std::to_string(w) + "x" + std::to_string(h);
    return false;
  }
  unsigned char* pixels =
      stbi_load_from_memory(bytes, static_cast<int>(size), &w, &h, &channels, 4);
  if (pixels == nullptr) {
    *error = stbi_failure_reason() != nullptr ? stbi_failure_reason() : "unknown error";
    return false;
  }
  *width = w;
  *height = h;
  rgba->assign(pixels, pixels + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  stbi_image_free(pixels);
  return true;
}

}  // namespace avp::gltf

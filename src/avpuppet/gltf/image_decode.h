// Decoding of a texture's encoded bytes (PNG, JPEG, ...) with stb_image, kept out of the
// loader so that only this file sees stb's header.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace avp::gltf {

// Decodes `size` bytes into 8-bit RGBA rows from the top. False with `error` set when the
// bytes are not an image stb_image reads, or the image is empty or implausibly large.
bool DecodeImage(const unsigned char* bytes, std::uint64_t size, int* width, int* height,
                 std::vector<std::uint8_t>* rgba, std::string* error);

}  // namespace avp::gltf

// The one translation unit that compiles tinygltf (Debian's libtinygltf-dev header, with
// Debian's nlohmann-json). Images are not decoded by tinygltf: the loader installs its own
// callback and decodes with stb_image after checking the bytes' range (tinygltf 2.7 reads an
// image's bufferView without checking it lies inside its buffer). Nothing is ever written.
// TINYGLTF_NO_STB_IMAGE(_WRITE) are set for the whole library (CMakeLists.txt): every file that
// includes tiny_gltf.h must see the same TinyGLTF class.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>

// libFuzzer harness: glTF 2.0 avatars, as GLB (VRM is GLB) or as .gltf JSON, with and without
// the rule that an avatar must have morph targets.
#include <cstring>

#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/gltf/gltf_loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const auto path = avp::testing::WriteFuzzInput(data, size, binary ? "avatar.glb" : "avatar.gltf");
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::gltf::LoadAvatarAsset(path); });
  avp::testing::ExpectReadsOrRefuses(
      path, [&] { avp::gltf::LoadAvatarAsset(path, {.require_targets = true}); });
  return 0;
}

// libFuzzer harness: the avatar mappings given with --mapping (the built-in head's control
// gains, and the face-state mapping), both JSON.
#include "avpuppet/avatar/controls.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/core/testing/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "mapping.json");
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::avatar::LoadMapping(path); });
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::avatar::LoadFaceMapping(path); });
  return 0;
}

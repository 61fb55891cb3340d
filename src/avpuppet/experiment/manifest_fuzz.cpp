// libFuzzer harness: the stimulus manifest (manifest.csv, which `experiment` serves from).
#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/experiment/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "manifest.csv");
  avp::testing::ExpectReadsOrRefuses(
      path, [&] { avp::experiment::ReadManifest(path, /*check_files=*/false); });
  return 0;
}

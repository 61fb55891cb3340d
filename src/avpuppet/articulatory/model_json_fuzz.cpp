// libFuzzer harness: speaker models (`train-model`, --model) and generic priors (`train-prior`),
// both JSON.
#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/core/testing/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "model.json");
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::articulatory::LoadModel(path); });
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::articulatory::LoadPrior(path); });
  return 0;
}

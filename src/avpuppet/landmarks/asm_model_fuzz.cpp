// libFuzzer harness: the active shape model file (`train-asm`, --landmarks asm:FILE).
#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/landmarks/asm_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "model.asm");
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::landmarks::LoadAsmModel(path); });
  return 0;
}

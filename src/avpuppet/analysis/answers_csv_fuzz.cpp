// libFuzzer harness: the experiment's answers table (`analyze`'s input).
#include "avpuppet/analysis/answers.h"
#include "avpuppet/core/testing/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "answers.csv");
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::analysis::ReadAnswers(path); });
  return 0;
}

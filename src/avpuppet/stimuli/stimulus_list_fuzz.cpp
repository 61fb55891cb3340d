// libFuzzer harness: the recording list `stimuli` makes stimuli from.
#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/stimuli/stimulus_list.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "recordings.csv");
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::stimuli::ReadRecordingList(path); });
  return 0;
}

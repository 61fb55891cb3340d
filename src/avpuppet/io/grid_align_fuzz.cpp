// libFuzzer harness: GRID word alignments (.align).
#include <cmath>

#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/io/grid_align.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "clip.align");
  avp::testing::ExpectReadsOrRefuses(path, [&] {
    for (const avp::io::AlignedWord& word : avp::io::ReadGridAlign(path))
      avp::testing::FuzzExpect(std::isfinite(word.start_s) && word.start_s <= word.end_s,
                               "a word whose times are not finite or run backwards");
  });
  return 0;
}

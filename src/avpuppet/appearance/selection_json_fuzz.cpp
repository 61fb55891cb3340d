// libFuzzer harness: a selection folder's selection.json (`select-frames`).
#include "avpuppet/appearance/selection_file.h"
#include "avpuppet/core/testing/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "selection.json");
  avp::testing::ExpectReadsOrRefuses(path,
                                     [&] { avp::appearance::ReadSelection(path.parent_path()); });
  return 0;
}

// libFuzzer harness: DeepLabCut label tables (the TaL lip labels' layout).
#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/io/deeplabcut_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "CollectedData.csv");
  avp::testing::ExpectReadsOrRefuses(path, [&] {
    const avp::io::DeepLabCutTable table = avp::io::ReadDeepLabCutCsv(path);
    for (const avp::io::DeepLabCutRow& row : table.rows)
      avp::testing::FuzzExpect(row.parts.size() == table.bodyparts.size(),
                               "a row whose point count is not the table's body-part count");
  });
  return 0;
}

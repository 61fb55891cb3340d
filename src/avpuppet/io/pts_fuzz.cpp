// libFuzzer harness: iBUG .pts landmark files.
#include <cmath>

#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/io/pts.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "face.pts");
  avp::testing::ExpectReadsOrRefuses(path, [&] {
    for (const avp::Point2& p : avp::io::ReadPtsPoints(path))
      avp::testing::FuzzExpect(
          std::isfinite(p.x) && std::isfinite(p.y) && std::abs(p.x) <= 1e6 && std::abs(p.y) <= 1e6,
          "a coordinate that is not finite or beyond 1e6 read");
  });
  avp::testing::ExpectReadsOrRefuses(path, [&] { avp::io::ReadPts(path); });
  return 0;
}

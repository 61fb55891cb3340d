// libFuzzer harness: the parameter table (`avpuppet params`' CSV, which render reads).
#include <cmath>

#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/core/testing/fuzz_input.h"

namespace {

bool Finite(double value) { return std::isfinite(value); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using avp::testing::FuzzExpect;
  const auto path = avp::testing::WriteFuzzInput(data, size, "params.csv");
  avp::testing::ExpectReadsOrRefuses(path, [&] {
    for (const avp::articulatory::ParamsRecord& r : avp::articulatory::ReadParamsCsv(path)) {
      FuzzExpect(Finite(r.timestamp_s), "a non-finite timestamp read");
      if (!r.success) continue;
      FuzzExpect(Finite(r.pose.tx_mm) && Finite(r.pose.ty_mm) && Finite(r.pose.tz_mm) &&
                     Finite(r.pose.rx_rad) && Finite(r.pose.ry_rad) && Finite(r.pose.rz_rad),
                 "a non-finite head pose read");
      FuzzExpect(Finite(r.head_to_image.scale) && r.head_to_image.scale > 0 &&
                     Finite(r.head_to_image.tx) && Finite(r.head_to_image.ty),
                 "a head scale or position that is not finite and positive read");
      for (const double p : r.parameters) FuzzExpect(Finite(p), "a non-finite parameter read");
    }
  });
  return 0;
}

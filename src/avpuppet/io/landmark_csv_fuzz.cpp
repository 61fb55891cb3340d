// libFuzzer harness: the landmark table (`avpuppet track`'s CSV, or OpenFace's).
#include <cmath>

#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/io/landmark_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = avp::testing::WriteFuzzInput(data, size, "track.csv");
  avp::testing::ExpectReadsOrRefuses(path, [&] {
    for (const avp::TrackRecord& record : avp::io::ReadLandmarkCsv(path)) {
      avp::testing::FuzzExpect(std::isfinite(record.timestamp_s), "a non-finite timestamp read");
      if (!record.success) continue;
      for (const avp::Point2& p : record.landmarks.points)
        avp::testing::FuzzExpect(std::isfinite(p.x) && std::isfinite(p.y),
                                 "a non-finite landmark read");
    }
  });
  return 0;
}

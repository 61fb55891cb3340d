// libFuzzer harness: a landmark table's sidecar (`avpuppet track`'s clip.csv.json), read with the
// table it describes. "DIGEST" in the input stands for that table's digest, so that the fuzzer
// gets past the check that ties a sidecar to its table to the fields after it.
#include <cmath>
#include <string>

#include "avpuppet/core/json_fields.h"
#include "avpuppet/core/testing/fuzz_input.h"
#include "avpuppet/io/landmark_csv.h"

namespace {

// One tracked frame, written once per process.
const std::filesystem::path& Table() {
  static const std::filesystem::path table = [] {
    const std::filesystem::path path = avp::testing::FuzzScratchDir() / "track.csv";
    avp::TrackRecord record;
    record.success = true;
    record.confidence = 0.9;
    for (int i = 0; i < avp::kLandmarkCount; ++i) record.landmarks[i] = {100.0 + i, 200.0 - i};
    avp::io::WriteLandmarkCsv(path, {record});
    return path;
  }();
  return table;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path& table = Table();
  static const std::string digest = avp::json_fields::Digest(avp::json_fields::ReadText(table));
  std::string text(reinterpret_cast<const char*>(data), size);
  for (std::size_t at = text.find("DIGEST"); at != std::string::npos; at = text.find("DIGEST", at))
    text.replace(at, 6, digest);
  const auto sidecar = avp::testing::WriteFuzzInput(
      reinterpret_cast<const std::uint8_t*>(text.data()), text.size(), "track.csv.json");
  avp::testing::ExpectReadsOrRefuses(sidecar, [&] {
    const avp::io::LandmarkTable read = avp::io::ReadLandmarkTable(table);
    avp::testing::FuzzExpect(read.records.size() == 1, "the table's one row lost");
    if (!read.metadata) return;
    const avp::io::TrackMetadata& m = *read.metadata;
    avp::testing::FuzzExpect(
        m.width >= 0 && m.height >= 0 && std::isfinite(m.fps) && std::isfinite(m.native_fps),
        "a frame size or rate out of range read");
    if (m.camera)
      avp::testing::FuzzExpect(m.camera->focal_px > 0 && std::isfinite(m.camera->focal_px) &&
                                   std::isfinite(m.camera->cx) && std::isfinite(m.camera->cy),
                               "a camera out of range read");
  });
  return 0;
}

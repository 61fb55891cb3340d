// libFuzzer harness: a selection folder's annotations.json (`annotate`'s labels), read against
// a fixed selection of one eye item and one mouth item whose digest the seeds carry.
#include "avpuppet/appearance/selection_file.h"
#include "avpuppet/core/testing/fuzz_input.h"

namespace {

avp::appearance::Selection FixedSelection() {
  using avp::appearance::Region;
  avp::appearance::Selection selection;
  selection.inputs = {"clip.mp4"};
  selection.frames_considered = 10;
  selection.items = {
      {.id = "eye_l-000", .region = Region::kEyeLeft, .input = "clip.mp4"},
      {.id = "mouth-000", .region = Region::kMouth, .input = "clip.mp4", .frame = 3}};
  selection.digest = "fuzz-selection";
  return selection;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const avp::appearance::Selection selection = FixedSelection();
  const auto path = avp::testing::WriteFuzzInput(data, size, "annotations.json");
  avp::testing::ExpectReadsOrRefuses(
      path, [&] { avp::appearance::ReadAnnotations(path.parent_path(), selection); });
  return 0;
}

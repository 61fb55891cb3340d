// Eyelids from the image on real speech: GRID talker s1. The appearance workflow as a user runs
// it - select frames from the speaker's clips, label the eye crops, train, apply - with the eye
// labels a person set on the selected crops (testdata/grid_s1_eyelids.csv: clip, frame, eye,
// closure 0 open .. 1 closed, set by looking at each crop). Clip bbaf2n has a double blink (lids
// shut at frames 43-44 and 50-53); its crops are left out of the training, so it is unseen data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <tuple>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/appearance/eyelids.h"
#include "avpuppet/appearance/select_job.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/io/csv_reader.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::appearance {
namespace {

namespace fs = std::filesystem;

using LabelKey = std::tuple<std::string, int, std::string>;  // clip, frame, eye

std::map<LabelKey, double> PersonLabels() {
  const char* source = std::getenv("AVP_SOURCE_DIR");
  io::CsvReader csv(fs::path(source ? source : ".") /
                    "src/avpuppet/appearance/testdata/grid_s1_eyelids.csv");
  const std::size_t clip = csv.Column("clip"), frame = csv.Column("frame"), eye = csv.Column("eye"),
                    eyelid = csv.Column("eyelid");
  std::map<LabelKey, double> labels;
  while (csv.Next())
    labels[{std::string(csv.Cell(clip)), int(csv.Integer(frame)), std::string(csv.Cell(eye))}] =
        csv.Number(eyelid);
  return labels;
}

struct Series {
  std::vector<double> image;      // mean of both eyes, appearance map
  std::vector<double> landmarks;  // mean of both eyes, lid landmarks
};

TEST(GridS1Eyelids, BlinkShowsWhereItIsAndNowhereElse) {
  const auto data = FindDataDir();
  if (!data || !fs::exists(*data / "grid/s1/bbaf2n.mpg"))
    GTEST_SKIP() << "GRID s1 not found (set AVP_DATA_DIR or put ../shared/data beside the source)";
  std::vector<std::string> clips;
  for (const auto& e : fs::directory_iterator(*data / "grid/s1"))
    if (e.path().extension() == ".mpg") clips.push_back(e.path().string());
  std::sort(clips.begin(), clips.end());
  ASSERT_EQ(clips.size(), 60u);

  testing::TempDir dir;
  auto tracker = tracking::CreateFaceTracker({});
  const SelectJobResult selected =
      SelectFramesForAnnotation(clips, *tracker, dir.path() / "selection", {});
  const Selection selection = ReadSelection(dir.path() / "selection");
  Annotations annotations = ReadAnnotations(dir.path() / "selection", selection);
  // The person's labels replace the automatic ones wherever they label the same crop.
  const std::map<LabelKey, double> person = PersonLabels();
  int eyes = 0, matched = 0;
  for (const SelectionItem& item : selection.items) {
    if (item.region == Region::kMouth) continue;
    if (fs::path(item.input).stem() == "bbaf2n") {
      annotations.labels.erase(item.id);
      continue;
    }
    ++eyes;
    const auto it = person.find(
        {fs::path(item.input).stem().string(), item.frame, std::string(RegionName(item.region))});
    if (it == person.end()) continue;
    annotations.labels[item.id] = {it->second, std::nullopt, "person"};
    ++matched;
  }
  std::printf(
      "%d eye crops selected from %d frames; %d labelled by a person, the rest from the "
      "landmarks\n",
      eyes, selected.frames_with_face, matched);
  // The labels were set on a selection from these clips; a change that moves the selection
  // leaves most crops unlabelled and is caught here rather than as a weaker model.
  ASSERT_GE(matched, eyes * 3 / 4);
  const AppearanceModel model = TrainAppearance(selection, annotations, {});
  ASSERT_TRUE(model.eyelid);
  std::printf("%s", FormatAppearanceReport(model).c_str());

  video::SourceOptions source;
  source.path = *data / "grid/s1/bbaf2n.mpg";
  auto stream = tracking::OpenSource(source, true);
  Series s;
  std::vector<Shape68> shapes;
  tracking::TrackSource(*stream, *tracker, [&](const Frame& frame, const TrackRecord& record) {
    EXPECT_TRUE(record.success) << "frame " << frame.index;
    const AppearanceReading state = EstimateAppearance(model, frame.image, record.landmarks);
    s.image.push_back((state.eyelid.left + state.eyelid.right) / 2);
    shapes.push_back(record.landmarks);
    return true;
  });
  const Eyelids open = OpenEyeReference(shapes);
  for (const Shape68& shape : shapes)
    s.landmarks.push_back((LandmarkClosure(EyeOpening(shape, Region::kEyeLeft), open.left) +
                           LandmarkClosure(EyeOpening(shape, Region::kEyeRight), open.right)) /
                          2);
  ASSERT_EQ(s.image.size(), 75u);

  const auto peak = [](const std::vector<double>& v, int from, int to) {
    return *std::max_element(v.begin() + from, v.begin() + to + 1);
  };
  const auto outside = [](const std::vector<double>& v) {
    double m = 0;
    for (int i = 0; i < int(v.size()); ++i)
      if (i < 41 || i > 63) m = std::max(m, v[std::size_t(i)]);
    return m;
  };
  std::printf(
      "bbaf2n eyelid closure: image map peaks %.2f (frames 42-46) and %.2f (49-55), at "
      "most %.2f outside 41-63; landmarks peak %.2f and %.2f, at most %.2f outside\n",
      peak(s.image, 42, 46), peak(s.image, 49, 55), outside(s.image), peak(s.landmarks, 42, 46),
      peak(s.landmarks, 49, 55), outside(s.landmarks));
  // Both closures of the double blink read as closed, and nothing else in the clip does.
  EXPECT_GT(peak(s.image, 42, 46), 0.8);
  EXPECT_GT(peak(s.image, 49, 55), 0.8);
  EXPECT_LT(outside(s.image), 0.2);
  // Frames 47-48 between the two closures are half open: the map follows the lid, not a blink
  // detector's on/off.
  EXPECT_LT(s.image[47], 0.5);
  // dlib's lid points do not close on a shut eye: the landmark estimate sees only half a blink.
  EXPECT_LT(peak(s.landmarks, 42, 55), 0.7);
}

}  // namespace
}  // namespace avp::appearance

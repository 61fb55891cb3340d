// Corrected frames teach a personal tracker what the generic one gets wrong. dlib's lid points
// stop halfway on a shut eye, and the articulatory model has no eyelid mode, so a personal
// tracker trained on the generic tracker's (denoised) labels cannot blink. Here a person's
// corrections close the lids: the eyelid closure a person set by eye on GRID s1's selected eye
// crops (appearance/testdata/grid_s1_eyelids.csv) is turned into lid landmarks, as someone
// dragging the upper lid points down to the lower lid would place them, and written as a
// landmark review folder. The personal tracker trained with that folder must close its lids on
// the held-out clip bbaf2n's double blink more than the one trained without it, and stay open
// elsewhere.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <tuple>

#include "avpuppet/appearance/eyelids.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/io/csv_reader.h"
#include "avpuppet/personal/landmark_review.h"
#include "avpuppet/personal/personal_tracker.h"
#include "avpuppet/personal/speaker_frames.h"
#include "avpuppet/video/image_io.h"

namespace avp::personal {
namespace {

namespace fs = std::filesystem;
using appearance::Region;

// (clip, frame) -> closure per eye (left, right); -1 where that eye was not labelled.
std::map<std::pair<std::string, int>, Eyelids> ReadLabels() {
  const char* source = std::getenv("AVP_SOURCE_DIR");
  io::CsvReader csv(fs::path(source ? source : ".") /
                    "src/avpuppet/appearance/testdata/grid_s1_eyelids.csv");
  const std::size_t clip = csv.Column("clip"), frame = csv.Column("frame"), eye = csv.Column("eye"),
                    eyelid = csv.Column("eyelid");
  std::map<std::pair<std::string, int>, Eyelids> labels;
  while (csv.Next()) {
    auto [it, added] = labels.try_emplace({std::string(csv.Cell(clip)), int(csv.Integer(frame))},
                                          Eyelids{-1.0, -1.0});
    it->second.*
        appearance::EyelidOf(csv.Cell(eye) == "eye_l" ? Region::kEyeLeft : Region::kEyeRight) =
        csv.Number(eyelid);
  }
  return labels;
}

// The lid points as a person closing the eye to `closure` would drag them: each upper lid point
// moves along the line to its lower partner until the opening is (1 - closure) x the open eye's.
void CloseLids(Shape68* shape, Region eye, double closure, double open_reference) {
  const int b = eye == Region::kEyeLeft ? landmark::kLeftEyeFirst : landmark::kRightEyeFirst;
  const double width = Distance((*shape)[b], (*shape)[b + 3]);
  for (auto [upper, lower] : {std::pair{b + 1, b + 5}, std::pair{b + 2, b + 4}}) {
    const Point2 u = (*shape)[upper], l = (*shape)[lower];
    const double now = Distance(u, l), want = (1.0 - closure) * open_reference * width;
    if (now < 1e-9) continue;
    (*shape)[upper] = l + (want / now) * (u - l);
  }
}

// Each eye's closure per frame of `clip` tracked by `tracking`, against the clip's median.
std::vector<Eyelids> Closures(const fs::path& clip, const tracking::TrackingOptions& tracking) {
  tracking::TrackVideoOptions options;
  options.source.path = clip;
  options.tracking = tracking;
  const tracking::TrackVideoResult r = tracking::TrackVideo(options);
  std::vector<Shape68> shapes;
  for (const TrackRecord& record : r.records) shapes.push_back(record.landmarks);
  const Eyelids open = appearance::OpenEyeReference(shapes);
  std::vector<Eyelids> closures;
  for (const Shape68& s : shapes)
    closures.push_back(
        {appearance::LandmarkClosure(appearance::EyeOpening(s, Region::kEyeLeft), open.left),
         appearance::LandmarkClosure(appearance::EyeOpening(s, Region::kEyeRight), open.right)});
  return closures;
}

struct BlinkFigures {
  double first = 0, second = 0, outside = 0;  // peak closure, mean of the eyes
};
BlinkFigures Blinks(const std::vector<Eyelids>& closures) {
  BlinkFigures f;
  for (std::size_t k = 0; k < closures.size(); ++k) {
    const double c = (closures[k].left + closures[k].right) / 2;
    if (k >= 42 && k <= 45) f.first = std::max(f.first, c);
    if (k >= 49 && k <= 54) f.second = std::max(f.second, c);
    if (k < 41 || k > 63) f.outside = std::max(f.outside, c);
  }
  return f;
}

TEST(LandmarkCorrections, CorrectedLidsTeachAPersonalTrackerToBlink) {
  const auto data = FindDataDir();
  if (!data || !fs::is_directory(*data / "grid/s1"))
    GTEST_SKIP() << "GRID s1 not found (set AVP_DATA_DIR or put ../shared/data beside the source)";
  const auto labels = ReadLabels();
  std::set<std::string> clip_names;
  for (const auto& [key, closure] : labels)
    if (key.first != "bbaf2n") clip_names.insert(key.first);  // bbaf2n is held out
  std::vector<std::string> clips;
  for (const std::string& name : clip_names)
    clips.push_back((*data / "grid/s1" / (name + ".mpg")).string());

  // The review folder: each labelled frame's crop and generic landmarks, lids set to the
  // person's closure. The same tracking pass (every face's crop, whatever its confidence)
  // then trains both personal trackers.
  testing::TempDir dir;
  const fs::path review_dir = dir.path() / "review";
  fs::create_directories(review_dir / "frames");
  SpeakerFramesOptions speaker;
  speaker.keep_crops = true;
  speaker.min_confidence = 0.0;
  const SpeakerFrames tracked = TrackSpeaker(clips, speaker);
  std::vector<Shape68> all;
  for (const SpeakerFrame& f : tracked.faces) all.push_back(f.shape);
  const Eyelids open = appearance::OpenEyeReference(all);
  LandmarkReview review;
  review.inputs = clips;
  LandmarkCorrections corrections;
  std::map<std::string, Shape68> corrected;
  for (const SpeakerFrame& f : tracked.faces) {
    const std::string name = fs::path(clips[std::size_t(f.input)]).stem().string();
    const auto it = labels.find({name, f.frame});
    if (it == labels.end()) continue;
    ReviewItem item;
    item.id = "frame-" + std::to_string(review.items.size() + 1);
    item.input = clips[std::size_t(f.input)];
    item.frame = f.frame;
    item.image = "frames/" + item.id + ".png";
    item.origin = f.origin;
    item.reason = "coverage";
    item.confidence = f.confidence;
    item.tracked = f.shape;
    for (Point2& p : item.tracked.points) p = p - f.origin;
    video::SaveImage(review_dir / item.image, f.crop);
    Shape68 shape = item.tracked;
    for (Region eye : {Region::kEyeLeft, Region::kEyeRight}) {
      const auto lid = appearance::EyelidOf(eye);
      if (it->second.*lid >= 0) CloseLids(&shape, eye, it->second.*lid, open.*lid);
    }
    corrected[item.id] = shape;
    review.items.push_back(std::move(item));
  }
  ASSERT_GE(review.items.size(), 100u);
  WriteLandmarkReview(review_dir, &review);
  corrections.review_digest = review.digest;
  for (const auto& [id, shape] : corrected)
    corrections.items[id] = {ReviewDecision::kCorrected, shape};
  WriteLandmarkCorrections(review_dir, review, corrections);

  PersonalTrackerOptions options;
  const PersonalTrackerResult plain =
      TrainPersonalTracker(tracked, dir.path() / "plain.asm", options);
  options.corrections = {review_dir};
  options.correction_weight = 5;
  const PersonalTrackerResult taught =
      TrainPersonalTracker(tracked, dir.path() / "taught.asm", options);
  EXPECT_EQ(taught.corrected, int(review.items.size()));
  // The reviewed frames take the place of automatic ones, then count 5 times each.
  const int n = int(review.items.size());
  EXPECT_EQ(plain.used, 2000);
  EXPECT_EQ(taught.used, 2000 - n + 5 * n);

  tracking::TrackingOptions generic, personal_plain, personal_taught;
  personal_plain.landmarks.backend = personal_taught.landmarks.backend = "asm";
  personal_plain.landmarks.model = dir.path() / "plain.asm";
  personal_taught.landmarks.model = dir.path() / "taught.asm";
  const fs::path held_out = *data / "grid/s1/bbaf2n.mpg";
  const BlinkFigures g = Blinks(Closures(held_out, generic));
  const BlinkFigures p = Blinks(Closures(held_out, personal_plain));
  const BlinkFigures t = Blinks(Closures(held_out, personal_taught));
  std::printf(
      "bbaf2n blink peaks (first, second; highest outside frames 41-63), %zu corrected frames:\n"
      "  generic %.2f %.2f (%.2f)\n  personal %.2f %.2f (%.2f)\n  personal + corrections %.2f "
      "%.2f (%.2f)\n",
      review.items.size(), g.first, g.second, g.outside, p.first, p.second, p.outside, t.first,
      t.second, t.outside);
  // Measured: generic 0.60 / 0.58, personal 0.60 / 0.68, with the corrections 0.68 / 0.76, all
  // at most 0.07 outside the blinks. The ASM's lid profiles limit how far the lids follow; the
  // eye appearance map (appearance/) reaches 0.99.
  EXPECT_GT(t.first, p.first + 0.05);
  EXPECT_GT(t.second, p.second + 0.05);
  EXPECT_LT(t.outside, 0.2);
}

}  // namespace
}  // namespace avp::personal

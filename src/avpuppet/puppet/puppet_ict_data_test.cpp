// The README's job with the default avatar: `puppet bbaf2n` renders the ICT face, and our own
// tracker, run on the rendered video, finds the face in every frame with its landmarks on the
// mesh's own landmark vertices; where the speaker's lips are shut (the leading silence, the /b/ of
// "bin") the avatar's are too, and its mouth opens and closes with the speaker's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>

#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/io/grid_align.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/puppet/framing.h"
#include "avpuppet/puppet/gltf_scene.h"
#include "avpuppet/puppet/render_job.h"
#include "avpuppet/render/renderer.h"
#include "avpuppet/video/video_source.h"

namespace avp::puppet {
namespace {

namespace fs = std::filesystem;
using articulatory::ParamsRecord;

double Opening(const ParamsRecord& r) {
  return articulatory::InnerLipOpening(articulatory::ToHeadFrame(r.landmarks, r.head_to_image));
}

// closure_eval's per-face rule: closed below the 2nd percentile plus a quarter of the 2nd-98th
// percentile range of that face's own opening.
double ClosedLevel(const std::vector<double>& opening) {
  const double low = Percentile(opening, 2);
  return low + 0.25 * (Percentile(opening, 98) - low);
}

fs::path Clip() {
  const auto data = FindDataDir();
  const fs::path clip = data ? *data / "grid/s1/bbaf2n.mpg" : fs::path();
  return data && fs::exists(clip) && DefaultAvatarFile() ? clip : fs::path();
}

#define AVP_REQUIRE_CLIP_AND_ICT()                                                                 \
  if (Clip().empty()) {                                                                            \
    if (DataRequired()) FAIL() << "grid/s1/bbaf2n.mpg or avatars/ict-face/ict-face.glb not found"; \
    GTEST_SKIP() << "shared data (grid/s1, avatars/ict-face) not found";                           \
  }

// As `avpuppet puppet CLIP` does: tracked and calibrated on itself. Once for the tests.
const std::vector<ParamsRecord>& Speaker() {
  static const std::vector<ParamsRecord> track = [] {
    auto tracker = tracking::CreateFaceTracker({});
    return pipeline::ParamsForInput(Clip().string(), {}, tracker.get()).track;
  }();
  return track;
}

std::vector<ParamsRecord> Track(const fs::path& video) {
  auto tracker = tracking::CreateFaceTracker({});
  return pipeline::ParamsForInput(video.string(), {}, tracker.get()).track;
}

TEST(PuppetIct, GridClipRendersAFaceOurTrackerFindsWithLipsThatMeetWhereTheSpeakers) {
  AVP_REQUIRE_CLIP_AND_ICT();
  const fs::path clip = Clip();
  const std::vector<ParamsRecord>& speaker = Speaker();
  RenderJobOptions options;
  options.avatar = ChooseAvatar("");
  ASSERT_FALSE(options.avatar.builtin());
  EXPECT_EQ(options.avatar.name, "ict-face.glb");
  EXPECT_TRUE(options.avatar.notice.empty()) << options.avatar.notice;
  options.audio = clip;
  testing::TempDir dir;
  const fs::path video = dir / "ict.mp4";
  const RenderJobResult result = RenderAvatarVideo(speaker, video, options);
  ASSERT_EQ(result.frames, 75);
  EXPECT_TRUE(result.audio);

  // The render, tracked.
  const std::vector<ParamsRecord> avatar = Track(video);
  ASSERT_EQ(avatar.size(), speaker.size());
  const long faces = std::count_if(avatar.begin(), avatar.end(), [](auto& r) { return r.success; });
  EXPECT_EQ(faces, 75);

  // The tracked points against the mesh's landmark vertices, projected as the job drew them.
  const std::vector<FaceState> states =
      avatar::FaceStatesForTrack(speaker, options.mapping, options.manipulations);
  avatar::GltfAvatar mesh(*options.avatar.asset);
  double worst = 0.0;
  for (const std::size_t f : {0u, 15u, 26u, 40u, 60u}) {
    ASSERT_TRUE(avatar[f].success);
    mesh.Pose(states[f]);
    const render::Scene scene =
        GltfAvatarScene(mesh, states[f].head, {}, options.width, options.height);
    const render::Mat4& m = scene.items.front().model;
    const auto project = [&](int id) {
      const gltf::Vec3 p = *mesh.Landmark(id);
      return render::ProjectToImage(scene.camera, options.width, options.height,
                                    {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12],
                                     m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
                                     m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]});
    };
    const Point2 l = project(36), r = project(45);
    const double iod = std::hypot(r.x - l.x, r.y - l.y);
    double error = 0.0;
    for (int id = 0; id < 68; ++id) {
      const Point2 p = project(id);
      error += std::hypot(avatar[f].landmarks[id].x - p.x, avatar[f].landmarks[id].y - p.y) / 68;
    }
    std::printf("frame %zu: tracked landmarks %.3f IOD from the mesh's (IOD %.0f px)\n", f,
                error / iod, iod);
    worst = std::max(worst, error / iod);
  }
  // 300-W's failure threshold is 0.08; the jaw line of a rendered head is where the two
  // conventions (mesh vertices, annotators' contour) differ most.
  EXPECT_LT(worst, 0.08);

  // Lips: closed where the speaker's are, open with them.
  std::vector<double> s_open, a_open;
  for (std::size_t i = 0; i < speaker.size(); ++i)
    if (speaker[i].success && avatar[i].success) {
      s_open.push_back(Opening(speaker[i]));
      a_open.push_back(Opening(avatar[i]));
    }
  const double s_closed = ClosedLevel(s_open), a_closed = ClosedLevel(a_open);
  const std::vector<io::AlignedWord> words =
      io::ReadGridAlign(fs::path(clip).replace_extension(".align"));
  ASSERT_EQ(words.front().word, "sil");
  ASSERT_EQ(words[1].word, "bin");
  int silence = 0, silence_closed = 0;
  for (std::size_t i = 0; i < std::size_t(words[0].end_s * 25); ++i)
    if (Opening(speaker[i]) < s_closed) {
      ++silence;
      silence_closed += Opening(avatar[i]) < a_closed;
    }
  bool bin_speaker = false, bin_avatar = false;
  for (long i = std::lround(words[1].start_s * 25) - 1; i < std::lround(words[1].end_s * 25); ++i) {
    bin_speaker |= Opening(speaker[std::size_t(i)]) < s_closed;
    bin_avatar |= Opening(avatar[std::size_t(i)]) < a_closed;
  }
  const double r = Correlation(s_open, a_open);
  std::printf(
      "ICT render of bbaf2n, tracked: %ld of 75 frames; leading silence with the speaker's lips "
      "shut: %d frames, the avatar's shut on %d; 'bin': speaker closes %d, avatar %d; inner-lip "
      "opening r = %.2f\n",
      faces, silence, silence_closed, int(bin_speaker), int(bin_avatar), r);
  ASSERT_GE(silence, 10);
  EXPECT_GE(silence_closed, 0.8 * silence);
  ASSERT_TRUE(bin_speaker);
  EXPECT_TRUE(bin_avatar);
  EXPECT_GT(r, 0.6);
}

// Lip-corner lift in head units: the mouth corners (48, 54) above the inner lips' middle.
double CornerLift(const ParamsRecord& r) {
  const Shape68 h = articulatory::ToHeadFrame(r.landmarks, r.head_to_image);
  return (h[62].y + h[66].y) / 2 - (h[48].y + h[54].y) / 2;
}

// A frown (GRID has none): the speaker's mouth corners lowered by a twentieth of the eye distance
// in the open frames of 30-59 (speech, past the leading silence; the most closed fifth of the
// clip, where the closed rest comes from, is left alone), the neighbouring lip points by half as
// much. The avatar's corners, as our tracker sees them on the render, drop with the speaker's:
// the landmark retargeting carries the depression (mouthFrown*).
TEST(PuppetIct, ASpeakersLoweredMouthCornersFrownTheAvatar) {
  AVP_REQUIRE_CLIP_AND_ICT();
  std::vector<double> opening;
  for (const ParamsRecord& r : Speaker()) opening.push_back(Opening(r));
  const double closed = Percentile(opening, 20);
  std::vector<ParamsRecord> frowning = Speaker();
  std::vector<std::size_t> frowned;
  for (std::size_t f = 30; f < 60; ++f) {
    if (opening[f] <= closed) continue;
    frowned.push_back(f);
    Shape68& p = frowning[f].landmarks;
    const double d = 0.05 * std::hypot(p[45].x - p[36].x, p[45].y - p[36].y);
    for (const int id : {48, 54, 60, 64}) p[id].y += d;
    for (const int id : {49, 53, 55, 59}) p[id].y += d / 2;
  }
  RenderJobOptions options;
  options.avatar = ChooseAvatar("ict");
  testing::TempDir dir;
  RenderAvatarVideo(Speaker(), dir / "plain.mp4", options);
  RenderAvatarVideo(frowning, dir / "frown.mp4", options);
  const std::vector<ParamsRecord> plain = Track(dir / "plain.mp4");
  const std::vector<ParamsRecord> frown = Track(dir / "frown.mp4");
  ASSERT_EQ(frown.size(), Speaker().size());
  double speaker_drop = 0, avatar_drop = 0, before = 0;
  int n = 0;
  for (const std::size_t f : frowned) {
    if (!plain[f].success || !frown[f].success) continue;
    speaker_drop += CornerLift(frowning[f]) - CornerLift(Speaker()[f]);
    avatar_drop += CornerLift(frown[f]) - CornerLift(plain[f]);
    ++n;
  }
  for (std::size_t f = 5; f < 25; ++f) before += CornerLift(frown[f]) - CornerLift(plain[f]);
  ASSERT_GE(n, 15);
  speaker_drop /= n;
  avatar_drop /= n;
  before /= 20;
  std::printf(
      "lowered corners: the speaker's lift changes by %.1f head units, the avatar's by %.1f "
      "(%.1f in the leading silence, untouched)\n",
      speaker_drop, avatar_drop, before);
  ASSERT_LT(speaker_drop, -4.0);
  EXPECT_LT(avatar_drop, 0.25 * speaker_drop);
  EXPECT_LT(std::abs(before), 0.5);
}

// Weighted RMS distance (head units of `to`: its outer eye corners 100 apart) between `from`,
// brought onto `to` by the best similarity, and `to`, over the points likeness fits (the inner
// lips left out, the brows at half weight).
double ShapeDistance(const Shape68& from, const Shape68& to) {
  using C = std::complex<double>;
  std::vector<C> a, b;
  std::vector<double> w;
  for (int i = 0; i < 60; ++i) {
    a.emplace_back(from[i].x, from[i].y);
    b.emplace_back(to[i].x, to[i].y);
    w.push_back(i >= 17 && i <= 26 ? 0.5 : 1.0);
  }
  C ma, mb;
  double total = 0;
  for (std::size_t i = 0; i < a.size(); ++i) ma += w[i] * a[i], mb += w[i] * b[i], total += w[i];
  ma /= total, mb /= total;
  C cross;
  double norm = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    cross += w[i] * (b[i] - mb) * std::conj(a[i] - ma), norm += w[i] * std::norm(a[i] - ma);
  const C z = cross / norm;
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += w[i] * std::norm(mb + z * (a[i] - ma) - b[i]);
  const double unit = 100.0 / std::hypot(to[45].x - to[36].x, to[45].y - to[36].y);
  return unit * std::sqrt(sum / total);
}

// --likeness: the ICT face's identity modes fitted to bbaf2n's closed rest. Tracked on a render
// at rest, the shaped face is nearer the speaker's than the default face, and the job renders it.
TEST(PuppetIct, LikenessBringsTheTrackedAvatarNearerTheSpeakersFace) {
  AVP_REQUIRE_CLIP_AND_ICT();
  const std::optional<avatar::SpeakerLandmarks> speaker =
      avatar::SpeakerClosedRest(Speaker(), avatar::FaceMapping{});
  ASSERT_TRUE(speaker.has_value());
  const AvatarChoice plain = ChooseAvatar("ict");
  ASSERT_TRUE(IdentityFileFor(plain).has_value());
  std::string summary;
  const AvatarChoice shaped = WithLikeness(plain, speaker->rest(), &summary);
  EXPECT_NE(summary.find("10 identity modes of ict-face-identity.glb"), std::string::npos)
      << summary;
  ASSERT_NE(shaped.retarget, nullptr);
  const std::optional<Shape68> seen_plain = TrackedRestLandmarks(plain);
  const std::optional<Shape68> seen_shaped = TrackedRestLandmarks(shaped);
  ASSERT_TRUE(seen_plain && seen_shaped);
  const double before = ShapeDistance(*seen_plain, speaker->rest());
  const double after = ShapeDistance(*seen_shaped, speaker->rest());
  std::printf(
      "likeness on bbaf2n: %s; the tracked avatar at rest %.2f -> %.2f head units from "
      "the speaker's closed rest\n",
      summary.c_str(), before, after);
  EXPECT_LT(after, 0.8 * before);

  RenderJobOptions options;
  options.avatar = plain;
  options.likeness = true;
  testing::TempDir dir;
  const RenderJobResult result = RenderAvatarVideo(Speaker(), dir / "likeness.mp4", options);
  EXPECT_EQ(result.frames, int(Speaker().size()));
  EXPECT_NE(result.likeness.find("identity modes"), std::string::npos);
  // The built-in head has no identity modes: a clear error.
  options.avatar = {};
  EXPECT_THROW(RenderAvatarVideo(Speaker(), dir / "builtin.mp4", options), std::runtime_error);
}

TEST(PuppetIct, FramedLikeTheSpeakerTheAvatarsEyesAreWhereTheSpeakersAre) {
  AVP_REQUIRE_CLIP_AND_ICT();
  const std::vector<ParamsRecord>& speaker = Speaker();
  RenderJobOptions options;
  options.avatar = ChooseAvatar("ict");
  options.frame_like_speaker = true;
  options.source = Clip();
  testing::TempDir dir;
  RenderAvatarVideo(speaker, dir / "framed.mp4", options);
  const std::vector<ParamsRecord> avatar = Track(dir / "framed.mp4");
  ASSERT_EQ(avatar.size(), speaker.size());
  const std::optional<SpeakerFraming> want = FramingOfTrack(speaker, 360, 288);
  const std::optional<SpeakerFraming> got = FramingOfTrack(avatar, 360, 288);
  ASSERT_TRUE(want && got);
  std::printf(
      "framed like the speaker (360x288): eye midpoint (%.1f, %.1f) px against the speaker's "
      "(%.1f, %.1f), eye distance %.1f px against %.1f\n",
      got->eye_mid.x, got->eye_mid.y, want->eye_mid.x, want->eye_mid.y, got->eye_distance,
      want->eye_distance);
  // The tracker puts the corners on the lids' outer ends; the mesh's landmark vertices sit within
  // a few percent of the eye distance from them.
  EXPECT_NEAR(got->eye_mid.x, want->eye_mid.x, 0.08 * want->eye_distance);
  EXPECT_NEAR(got->eye_mid.y, want->eye_mid.y, 0.08 * want->eye_distance);
  EXPECT_NEAR(got->eye_distance, want->eye_distance, 0.05 * want->eye_distance);

  // Framed like the speaker, the mouth shows its inside (teeth, tongue, lining: all warm) where
  // the lips part, not the bluish background: what lies in the mouth is cut to the opening as
  // the framed camera sees it. Judged inside the tracked inner-lip contour of the most open
  // frames.
  std::vector<double> opening;
  for (const ParamsRecord& r : avatar)
    if (r.success && r.has_landmarks) opening.push_back(Opening(r));
  ASSERT_FALSE(opening.empty());
  const double open = Percentile(opening, 80);
  video::SourceOptions source;
  source.path = dir / "framed.mp4";
  const std::unique_ptr<video::VideoSource> video = video::VideoSource::Open(source);
  Frame frame;
  int inside = 0, background = 0, frames = 0;
  for (std::size_t i = 0; i < avatar.size() && video->Read(&frame); ++i) {
    const ParamsRecord& r = avatar[i];
    if (!r.success || !r.has_landmarks || Opening(r) < open) continue;
    ++frames;
    const Shape68& p = r.landmarks;
    for (int y = 0; y < frame.image.height(); ++y)
      for (int x = 0; x < frame.image.width(); ++x) {
        // Even-odd rule over the inner contour 60-67.
        bool in = false;
        for (int a = landmark::kInnerLipFirst, b = landmark::kInnerLipLast;
             a <= landmark::kInnerLipLast; b = a++)
          if ((p[a].y > y) != (p[b].y > y) &&
              x < p[a].x + (y - p[a].y) * (p[b].x - p[a].x) / (p[b].y - p[a].y))
            in = !in;
        if (!in) continue;
        const std::uint8_t* bgr = frame.image.row(y) + 3 * x;
        ++inside;
        background += bgr[0] > bgr[2] + 4;
      }
  }
  std::printf("framed: %d px inside the open lips of %d frames, %d of them the background's\n",
              inside, frames, background);
  ASSERT_GT(inside, 10 * frames);
  EXPECT_LT(background, inside / 20);
}

}  // namespace
}  // namespace avp::puppet

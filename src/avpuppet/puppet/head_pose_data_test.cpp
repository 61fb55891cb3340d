// The head pose against a ground truth: the ICT avatar rendered as the puppet renders it, turned
// to known pitch, yaw and roll, tracked by our own tracker and fitted by FitHeadPose through the
// camera the params pipeline assumes for a video (CameraFor: the face at 1 m), and through the
// render's own camera; the tracked lips are checked against the mesh's lip vertices at every
// pose. Also the command that regenerates the face template (articulatory/face_template.h) from
// the frontal render. Set AVP_RENDER_DIR to keep the PNGs.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "avpuppet/articulatory/face_template.h"
#include "avpuppet/articulatory/head_pose.h"
#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/puppet/gltf_scene.h"
#include "avpuppet/render/renderer.h"
#include "avpuppet/tracking/track_video.h"
#include "avpuppet/video/image_io.h"

namespace avp::puppet {
namespace {

namespace fs = std::filesystem;
using articulatory::Camera;
using articulatory::HeadPose;
constexpr int kWidth = 720;  // the puppet's default picture
constexpr int kHeight = 576;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

fs::path IctGlb() {
  const auto data = FindDataDir();
  const fs::path glb = data ? *data / "avatars" / "ict-face" / "ict-face.glb" : fs::path();
  return data && fs::exists(glb) ? glb : fs::path();
}

#define AVP_REQUIRE_ICT()                                                    \
  if (IctGlb().empty()) {                                                    \
    if (DataRequired()) FAIL() << "avatars/ict-face/ict-face.glb not found"; \
    GTEST_SKIP() << "avatars/ict-face/ict-face.glb not found";               \
  }

struct Truth {
  double rx_deg, ry_deg, rz_deg;
};

struct Sample {
  Truth truth;
  bool tracked = false;
  Shape68 landmarks;              // tracked
  double lips_iod = 0.0;          // mean tracked 48-67 to the mesh's projected lip vertices, / IOD
  articulatory::Point3 pivot_mm;  // the neck pivot in the camera frame
  articulatory::Point3
      rest_mm[kLandmarkCount];  // the mesh's landmarks at rest, face template frame
};

// Each axis alone from -30 to 30 degrees, and three mixtures; the frontal pose first.
std::vector<Truth> Truths() {
  std::vector<Truth> truths;
  for (int axis = 0; axis < 3; ++axis)
    for (int deg : {0, -30, -20, -10, 10, 20, 30}) {
      if (deg == 0 && axis > 0) continue;
      Truth t{0, 0, 0};
      (axis == 0 ? t.rx_deg : axis == 1 ? t.ry_deg : t.rz_deg) = deg;
      truths.push_back(t);
    }
  truths.push_back({10, 20, 0});
  truths.push_back({-10, -20, 10});
  truths.push_back({15, 25, -10});
  return truths;
}

// The renders of `truths`, tracked; `focal_px` is the render camera's.
std::vector<Sample> RenderAndTrack(const std::vector<Truth>& truths, double* focal_px) {
  // The face template was measured on the unpainted face with its mouth lit as the face
  // (avatar/face_paint.h moves where the tracker puts the brows and lips by up to 3.4 mm, the
  // mouth's shade of avatar/mouth_shade.h its lips by up to 1.2 mm); the angles read the same.
  avatar::GltfAvatarOptions plain;
  plain.paint_face = false;
  plain.shade_mouth = false;
  const std::unique_ptr<avatar::GltfAvatar> ict = avatar::GltfAvatar::Load(IctGlb(), plain);
  render::KeepFreedMemoryInTheHeap();
  const std::unique_ptr<render::Renderer> renderer =
      render::Renderer::Create({.width = kWidth, .height = kHeight});
  auto tracker = tracking::CreateFaceTracker({});
  std::vector<Sample> samples;
  for (const Truth& t : truths) {
    FaceState state;
    state.head.rx = t.rx_deg * kDeg;
    state.head.ry = t.ry_deg * kDeg;
    state.head.rz = t.rz_deg * kDeg;
    ict->Pose(state);
    const render::Scene scene = GltfAvatarScene(*ict, state.head, {}, kWidth, kHeight);
    *focal_px = 0.5 * kHeight / std::tan(0.5 * scene.camera.fov_y_deg * kDeg);
    Frame frame;
    frame.image = renderer->Render(scene);
    if (const char* dir = std::getenv("AVP_RENDER_DIR")) {
      char name[64];
      std::snprintf(name, sizeof name, "pose_%+03.0f_%+03.0f_%+03.0f.png", t.rx_deg, t.ry_deg,
                    t.rz_deg);
      video::SaveImage(fs::path(dir) / name, frame.image);
    }
    tracker->Reset();
    const TrackRecord record = tracker->Track(frame);
    Sample& m = samples.emplace_back();
    m.truth = t;
    m.tracked = record.success;
    if (!record.success) continue;
    m.landmarks = record.landmarks;
    const gltf::Vec3 c = ict->neck_pivot();
    const render::Vec3& eye = scene.camera.eye;
    m.pivot_mm = {1000.0 * (c.x - eye[0]), -1000.0 * (c.y - eye[1]), 1000.0 * (eye[2] - c.z)};
    for (int id = 0; id < kLandmarkCount; ++id) {
      const gltf::Vec3 p = *ict->RestLandmark(id);
      m.rest_mm[id] = {1000.0 * (p.x - c.x), -1000.0 * (p.y - c.y), -1000.0 * (p.z - c.z)};
    }

    const render::Mat4& model = scene.items.front().model;
    const auto project = [&](int id) {
      const gltf::Vec3 p = *ict->Landmark(id);
      return render::ProjectToImage(
          scene.camera, kWidth, kHeight,
          {model[0] * p.x + model[4] * p.y + model[8] * p.z + model[12],
           model[1] * p.x + model[5] * p.y + model[9] * p.z + model[13],
           model[2] * p.x + model[6] * p.y + model[10] * p.z + model[14]});
    };
    const Point2 l = project(36), r = project(45);
    const double iod = std::hypot(r.x - l.x, r.y - l.y);
    for (int id = 48; id < 68; ++id) {
      const Point2 p = project(id);
      m.lips_iod += std::hypot(record.landmarks[id].x - p.x, record.landmarks[id].y - p.y) / 20;
    }
    m.lips_iod /= iod;
  }
  return samples;
}

struct AxisErrors {
  std::array<double, 3> mean{}, worst{};  // |estimate - truth|, degrees: pitch, yaw, roll
};

AxisErrors Evaluate(const std::vector<Sample>& samples, const Camera& camera,
                    const articulatory::HeadPoseFitOptions& options, bool print) {
  AxisErrors e;
  int n = 0;
  for (const Sample& m : samples) {
    if (!m.tracked) continue;
    const HeadPose pose = articulatory::FitHeadPose(m.landmarks, camera, options).pose;
    const std::array<double, 3> truth = {m.truth.rx_deg, m.truth.ry_deg, m.truth.rz_deg};
    const std::array<double, 3> got = {pose.rx_rad / kDeg, pose.ry_rad / kDeg, pose.rz_rad / kDeg};
    for (std::size_t k = 0; k < 3; ++k) {
      e.mean[k] += std::abs(got[k] - truth[k]);
      e.worst[k] = std::max(e.worst[k], std::abs(got[k] - truth[k]));
    }
    ++n;
    if (print)
      std::printf("  %5.0f %5.0f %5.0f -> %6.1f %6.1f %6.1f   Tz %.0f mm, lips %.3f IOD\n",
                  truth[0], truth[1], truth[2], got[0], got[1], got[2], pose.tz_mm, m.lips_iod);
  }
  for (double& v : e.mean) v /= std::max(n, 1);
  return e;
}

// The template: the ICT face's landmark vertices at rest, about its neck pivot, each moved at its
// depth to where our tracker puts that landmark on the frontal render (the mesh's vertex for
// the nose tip or a jaw point is not quite where the tracker's annotators put theirs: on the raw
// vertices the frontal render read 3 degrees of pitch). On a mismatch, or with
// AVP_PRINT_FACE_TEMPLATE=1, prints the table to paste into face_template.h.
TEST(FaceTemplate, IsWhereOurTrackerSeesTheIctFacesLandmarksAtRest) {
  AVP_REQUIRE_ICT();
  double focal = 0.0;
  const std::vector<Sample> front = RenderAndTrack({{0, 0, 0}}, &focal);
  ASSERT_TRUE(front[0].tracked);
  const Sample& s = front[0];
  const Camera camera = {focal, 0.5 * (kWidth - 1), 0.5 * (kHeight - 1)};
  std::array<articulatory::Point3, kLandmarkCount> want{};
  double worst = 0.0, moved = 0.0;
  for (int i = 0; i < kLandmarkCount; ++i) {
    const articulatory::Point3& rest = s.rest_mm[i];
    const double z = s.pivot_mm.z + rest.z;
    articulatory::Point3& w = want[static_cast<std::size_t>(i)];
    w = {(s.landmarks[i].x - camera.cx) * z / camera.focal_px - s.pivot_mm.x,
         (s.landmarks[i].y - camera.cy) * z / camera.focal_px - s.pivot_mm.y, rest.z};
    const articulatory::Point3& have = articulatory::kFaceTemplateMm[std::size_t(i)];
    worst = std::max(worst, std::hypot(w.x - have.x, w.y - have.y, w.z - have.z));
    moved = std::max(moved, std::hypot(w.x - rest.x, w.y - rest.y));
  }
  const char* print = std::getenv("AVP_PRINT_FACE_TEMPLATE");
  if (worst > 0.05 || (print && std::string(print) == "1")) {
    std::printf("inline constexpr std::array<Point3, kLandmarkCount> kFaceTemplateMm = {{\n");
    for (int id = 0; id < kLandmarkCount; ++id) {
      const articulatory::Point3& p = want[static_cast<std::size_t>(id)];
      std::printf("    {%.2f, %.2f, %.2f},  // %d\n", p.x, p.y, p.z, id);
    }
    std::printf("}};\n");
  }
  std::printf("template: at most %.1f mm from the mesh's vertices; table within %.3f mm\n", moved,
              worst);
  EXPECT_LT(worst, 0.05) << "face_template.h is not what the tracker sees (the table above is)";
  // The tracker's points stay near the mesh's (the jaw line differs most).
  EXPECT_LT(moved, 10.0);
  // The frame's sense: the subject's left eye on the image's right, the brows above the eyes, the
  // nose tip nearer the camera than the eyes.
  EXPECT_GT(articulatory::kFaceTemplateMm[45].x, articulatory::kFaceTemplateMm[36].x);
  EXPECT_LT(articulatory::kFaceTemplateMm[19].y, articulatory::kFaceTemplateMm[37].y);
  EXPECT_LT(articulatory::kFaceTemplateMm[30].z, articulatory::kFaceTemplateMm[36].z);
}

TEST(HeadPoseOnRenders, TheIctHeadTurnedToKnownAnglesReadsWithinThreeDegrees) {
  AVP_REQUIRE_ICT();
  double focal = 0.0;
  const std::vector<Sample> samples = RenderAndTrack(Truths(), &focal);
  ASSERT_TRUE(samples[0].tracked);
  // As articulatory::CameraFor has it for a video of this size: the first face at 1 m.
  const Camera pipeline =
      articulatory::WithFocalForFace(Camera::ForImage(kWidth, kHeight), samples[0].landmarks);
  Camera exact = pipeline;
  exact.focal_px = focal;

  std::printf("truth (rx ry rz deg) -> estimate through the pipeline's camera (f = %.0f px)\n",
              pipeline.focal_px);
  const AxisErrors p = Evaluate(samples, pipeline, {}, true);
  const AxisErrors x = Evaluate(samples, exact, {}, false);
  long tracked = std::count_if(samples.begin(), samples.end(), [](auto& s) { return s.tracked; });
  double worst_lips = 0.0;
  for (const Sample& s : samples) worst_lips = std::max(worst_lips, s.lips_iod);
  std::printf(
      "%ld of %zu renders tracked; mean |error| pitch %.2f, yaw %.2f, roll %.2f deg (worst %.1f, "
      "%.1f, %.1f) through the pipeline's camera; %.2f, %.2f, %.2f (worst %.1f, %.1f, %.1f) "
      "through the render's (f = %.0f px); lips at most %.3f IOD from the mesh's\n",
      tracked, samples.size(), p.mean[0], p.mean[1], p.mean[2], p.worst[0], p.worst[1], p.worst[2],
      x.mean[0], x.mean[1], x.mean[2], x.worst[0], x.worst[1], x.worst[2], focal, worst_lips);
  // What the fit costs a frame (tracking one takes about 1.4 ms here).
  const auto start = std::chrono::steady_clock::now();
  double sink = 0.0;
  constexpr int kRepeats = 20;
  for (int r = 0; r < kRepeats; ++r)
    for (const Sample& s : samples)
      if (s.tracked) sink += articulatory::FitHeadPose(s.landmarks, pipeline).rms_px;
  const double us =
      1e6 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
      (kRepeats * tracked);
  std::printf("FitHeadPose: %.0f us a frame (rms %.2f px)\n", us, sink / (kRepeats * tracked));
  EXPECT_EQ(tracked, static_cast<long>(samples.size()));
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_LT(p.mean[k], 3.0) << "axis " << k;
    EXPECT_LT(x.mean[k], 3.0) << "axis " << k;
  }
  EXPECT_LT(worst_lips, 0.08);
}

}  // namespace
}  // namespace avp::puppet

#include "avpuppet/avatar/head.h"

#include <gtest/gtest.h>

#include <cmath>

#include "avpuppet/articulatory/head_pose.h"

namespace avp::avatar {
namespace {

double MaxAbsPosition(const render::Mesh& mesh) {
  double m = 0;
  for (const render::Vertex& v : mesh.vertices)
    for (float c : v.position) m = std::max(m, std::abs(double(c)));
  return m;
}

TEST(Head, StaysUnderTheTriangleBudget) {
  Head head;
  const HeadMeshes& m = head.Pose({});
  EXPECT_LT(m.TriangleCount(), 15000u);
  EXPECT_GT(m.TriangleCount(), 8000u);
  // A head-sized object: within a 25 cm cube around the origin.
  EXPECT_LT(MaxAbsPosition(m.skin), 125.0);
  for (const render::Mesh* part : {&m.skin, &m.eyes, &m.lids, &m.teeth, &m.tongue}) {
    ASSERT_FALSE(part->indices.empty());
    for (std::uint32_t i : part->indices) ASSERT_LT(i, part->vertices.size());
    for (const render::Vertex& v : part->vertices)
      for (float c : v.position) ASSERT_TRUE(std::isfinite(c));
  }
}

TEST(Head, JawOpensTheMouthAndLipsCloseIt) {
  Head head;
  AvatarControls c;
  const double closed = head.Measure(c).lip_gap_mm;
  c.jaw_deg = 10;
  const double ten = head.Measure(c).lip_gap_mm;
  c.jaw_deg = 20;
  const double twenty = head.Measure(c).lip_gap_mm;
  EXPECT_LT(closed, 2.0);
  EXPECT_GT(ten, closed + 8.0);
  EXPECT_GT(twenty, ten + 8.0);
  // A bilabial with the jaw half open: the lower lip rises to meet the upper.
  c.jaw_deg = 8;
  c.lip_closing = 1.0;
  EXPECT_LT(head.Measure(c).lip_gap_mm, 1.5);
}

TEST(Head, RoundingNarrowsTheMouth) {
  Head head;
  AvatarControls c;
  c.jaw_deg = 6;
  const double rest = head.Measure(c).mouth_width_mm;
  c.lip_rounding = 1.0;
  const double rounded = head.Measure(c).mouth_width_mm;
  c.lip_rounding = -1.0;
  const double spread = head.Measure(c).mouth_width_mm;
  EXPECT_LT(rounded, 0.8 * rest);
  EXPECT_GT(spread, rest);
}

// Ray casting against a closed mesh: an odd number of crossings of a ray means inside.
bool InsideClosedMesh(const render::Mesh& mesh, const std::array<double, 3>& p) {
  int crossings = 0;
  const std::array<double, 3> dir = {0.577, 0.0, -0.816};  // any direction; avoid grid symmetry
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    std::array<double, 3> v[3];
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) v[k][c] = mesh.vertices[mesh.indices[t + k]].position[c];
    const auto sub = [](auto a, auto b) {
      return std::array<double, 3>{a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    };
    const auto cross = [](auto a, auto b) {
      return std::array<double, 3>{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                                   a[0] * b[1] - a[1] * b[0]};
    };
    const auto dot = [](auto a, auto b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    const auto e1 = sub(v[1], v[0]), e2 = sub(v[2], v[0]);
    const auto h = cross(dir, e2);
    const double det = dot(e1, h);
    if (std::abs(det) < 1e-12) continue;
    const auto s = sub(p, v[0]);
    const double u = dot(s, h) / det;
    if (u < 0 || u > 1) continue;
    const auto q = cross(s, e1);
    const double w = dot(dir, q) / det;
    if (w < 0 || u + w > 1) continue;
    if (dot(e2, q) / det > 0) ++crossings;
  }
  return crossings % 2 == 1;
}

TEST(Head, TongueNeverLeavesTheMouth) {
  // Checked against the posed skin itself, independently of the tongue's own clamp: the skin
  // with its mouth bag is one closed surface, and the mouth is outside the solid it encloses,
  // behind the lips. A tongue point inside the solid has gone through the cheek, chin or
  // palate.
  Head head;
  int checked = 0;
  for (double jaw : {0.0, 28.0})
    for (double tb : {-3.0, 3.0})
      for (double td : {-3.0, 3.0})
        for (double ttv : {-3.0, 3.0})
          for (double tth : {-3.0, 3.0}) {
            AvatarControls c;
            c.jaw_deg = jaw;
            c.tongue = {jaw > 0 ? 3.0 : -3.0, tb, td, ttv, tth};
            const HeadMeshes& m = head.Pose(c);
            for (std::size_t i = 0; i < m.tongue.vertices.size(); i += 5) {
              const float* p = m.tongue.vertices[i].position;
              ASSERT_FALSE(InsideClosedMesh(m.skin, {p[0], p[1], p[2]}))
                  << "tongue vertex " << i << " inside the head's solid at jaw " << jaw << " tb "
                  << tb << " td " << td << " ttv " << ttv << " tth " << tth;
              ++checked;
            }
          }
  EXPECT_GT(checked, 1000);
}

TEST(Head, TongueStaysInsideTheMouthOverTheParameterRanges) {
  Head head;
  double worst = 0;
  for (double jaw : {0.0, 14.0, 28.0})
    for (double tb : {-3.0, 3.0})
      for (double td : {-3.0, 3.0})
        for (double ttv : {-3.0, 3.0})
          for (double tth : {-3.0, 3.0})
            for (double jh : {-3.0, 3.0}) {
              AvatarControls c;
              c.jaw_deg = jaw;
              c.tongue = {jh, tb, td, ttv, tth};
              worst = std::max(worst, head.Measure(c).tongue_outside_mm);
            }
  EXPECT_LT(worst, 0.05);
}

TEST(Head, LidsCloseOverTheEyes) {
  Head head;
  AvatarControls c;
  EXPECT_LT(head.Measure(c).lid_cover.left, 0.05);
  c.eyelid.left = 1.0;
  const HeadMeasures m = head.Measure(c);
  EXPECT_GT(m.lid_cover.left, 0.95);
  EXPECT_LT(m.lid_cover.right, 0.05);  // the other eye stays open
}

TEST(Head, PoseIsDeterministic) {
  Head a, b;
  AvatarControls c;
  c.jaw_deg = 12;
  c.lip_rounding = 0.5;
  c.tongue.ttv = 2;
  const HeadMeshes& ma = a.Pose(c);
  const HeadMeshes& mb = b.Pose(c);
  ASSERT_EQ(ma.skin.vertices.size(), mb.skin.vertices.size());
  for (std::size_t i = 0; i < ma.skin.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(ma.skin.vertices[i].position[k], mb.skin.vertices[i].position[k]);
}

TEST(HeadModelMatrix, FollowsTheCameraAxesConvention) {
  // Positive pitch nods down: the nose tip (in front of the origin) goes down.
  HeadMotion nod;
  nod.rx = 0.2;
  const auto m = HeadModelMatrix(nod);
  const double tip_y = m[4 * 2 + 1] * 100.0;  // column z times z = 100
  EXPECT_LT(tip_y, 0.0);
  // Positive yaw turns the nose tip to image left (-x).
  HeadMotion turn;
  turn.ry = 0.2;
  EXPECT_LT(HeadModelMatrix(turn)[4 * 2 + 0], 0.0f);
  // Camera y points down: a positive ty moves the head down (-y in the head frame).
  HeadMotion down;
  down.ty = 10;
  EXPECT_FLOAT_EQ(HeadModelMatrix(down)[13], -10.0f);
}

TEST(HeadModelMatrix, TurnsTheHeadAsTheParamsTablesPoseDoes) {
  // The avatar's rotation, seen in camera axes (F = diag(1, -1, -1) both sides), is the pose
  // fit's camera_from_head for the same Euler angles, also when all three are at work: the order
  // is OpenFace's.
  articulatory::HeadPose pose;
  pose.rx_rad = 0.4, pose.ry_rad = -0.6, pose.rz_rad = 0.3;
  HeadMotion motion;
  motion.rx = pose.rx_rad, motion.ry = pose.ry_rad, motion.rz = pose.rz_rad;
  const auto m = HeadModelMatrix(motion);
  const articulatory::Rotation3 want = articulatory::CameraFromHead(pose);
  const double flip[3] = {1.0, -1.0, -1.0};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col)
      EXPECT_NEAR(flip[row] * flip[col] * m[std::size_t(4 * col + row)],
                  want[std::size_t(3 * row + col)], 1e-6)
          << row << "," << col;
}

}  // namespace
}  // namespace avp::avatar

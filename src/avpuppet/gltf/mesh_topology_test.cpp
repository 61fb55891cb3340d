// Welding by position, open rims, texture islands and the inside test, on small solids whose
// answers are known: a cube, the cube without its top, a cube split along a "UV seam".
#include "avpuppet/gltf/mesh_topology.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace avp::gltf {
namespace {

// The unit cube [0, 1]^3: 8 corners, 12 triangles, outward counter-clockwise.
struct Mesh {
  std::vector<Vec3> positions;
  std::vector<std::uint32_t> indices;
};

Mesh Cube(bool with_top = true) {
  Mesh m;
  for (int i = 0; i < 8; ++i) {
    m.positions.push_back(
        {static_cast<float>(i & 1), static_cast<float>((i >> 1) & 1), static_cast<float>(i >> 2)});
  }
  // Faces as corner quads (counter-clockwise seen from outside).
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int f = 0; f < 6; ++f) {
    if (!with_top && f == 3) continue;  // y = 1
    const int* q = faces[f];
    for (int k : {0, 1, 2, 0, 2, 3}) m.indices.push_back(static_cast<std::uint32_t>(q[k]));
  }
  return m;
}

std::vector<std::array<Vec3, 3>> Triangles(const Mesh& m) {
  std::vector<std::array<Vec3, 3>> out;
  for (std::size_t t = 0; t < m.indices.size(); t += 3) {
    out.push_back(
        {m.positions[m.indices[t]], m.positions[m.indices[t + 1]], m.positions[m.indices[t + 2]]});
  }
  return out;
}

TEST(MeshTopology, InsideTestOfAClosedCubeIncludingPointsOnItsEdgesAndCornerLines) {
  const ClosedSurface cube(Triangles(Cube()));
  std::mt19937 random(7);
  std::uniform_real_distribution<float> u(-0.5f, 1.5f);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 p{u(random), u(random), u(random)};
    const bool inside = p.x > 0 && p.x < 1 && p.y > 0 && p.y < 1 && p.z > 0 && p.z < 1;
    // Points within the nudge of a face are not asked about.
    const float margin = std::min({std::abs(p.x), std::abs(p.x - 1), std::abs(p.z),
                                   std::abs(p.z - 1), std::abs(p.y), std::abs(p.y - 1)});
    if (margin < 1e-4f) continue;
    EXPECT_EQ(cube.Contains(p), inside) << p.x << " " << p.y << " " << p.z;
  }
  // A ray straight up a diagonal of a face or through the cube's vertical edges and corners: the
  // shared edges must count once, not twice or never.
  EXPECT_TRUE(cube.Contains({0.5f, 0.5f, 0.5f}));
  EXPECT_TRUE(cube.Contains({0.25f, 0.5f, 0.25f}));  // below the top's diagonal x = z
  EXPECT_FALSE(cube.Contains({0.5f, 1.5f, 0.5f}));
  EXPECT_EQ(cube.Crossings({0.5f, -1.0f, 0.5f}), 2);
  for (const Vec3& below : {Vec3{0, -1, 0}, Vec3{1, -1, 1}, Vec3{0.5f, -1, 0.5f}, Vec3{1, -1, 0}}) {
    EXPECT_EQ(cube.Crossings(below) % 2, 0) << below.x << " " << below.z;  // corner lines
  }
  EXPECT_EQ(cube.Crossings({2.0f, -1.0f, 0.5f}), 0);
}

TEST(MeshTopology, AnOpenTopIsOneLoopOfFourAndItsCapClosesTheCube) {
  const Mesh open = Cube(false);
  const auto loops = BoundaryLoops(open.positions, open.indices);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_EQ(loops[0], (std::vector<std::uint32_t>{2, 3, 6, 7}));  // the corners at y = 1
  EXPECT_TRUE(BoundaryLoops(Cube().positions, Cube().indices).empty());

  const auto cap = CapLoops(open.positions, open.indices);
  EXPECT_EQ(cap.size(), 4u);  // one fan triangle per open edge
  std::vector<std::array<Vec3, 3>> closed = Triangles(open);
  closed.insert(closed.end(), cap.begin(), cap.end());
  const ClosedSurface capped(closed);
  EXPECT_TRUE(capped.Contains({0.3f, 0.6f, 0.7f}));
  EXPECT_FALSE(capped.Contains({0.3f, 1.2f, 0.7f}));
  // Without the cap, the open box counts one crossing fewer from inside.
  EXPECT_EQ(ClosedSurface(Triangles(open)).Crossings({0.3f, 0.6f, 0.7f}), 0);
}

TEST(MeshTopology, SeamCopiesWeldForTheRimButSplitTheIslands) {
  // Two quads side by side sharing the edge x = 1, the second with its own copies of that
  // edge's vertices (a UV seam), and a third quad far away.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},   // quad A
                 {1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0},   // quad B, 4 and 7 copy 1 and 2
                 {5, 0, 0}, {6, 0, 0}, {6, 1, 0}, {5, 1, 0}};  // quad C
  for (std::uint32_t base : {0u, 4u, 8u}) {
    for (std::uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + k);
  }
  const std::vector<std::uint32_t> rep = PositionRepresentatives(m.positions);
  EXPECT_EQ(rep[4], 1u);
  EXPECT_EQ(rep[7], 2u);
  EXPECT_EQ(rep[5], 5u);
  int count = 0;
  const std::vector<int> islands = TriangleIslands(m.indices, m.positions.size(), &count);
  EXPECT_EQ(count, 3);
  EXPECT_EQ(islands, (std::vector<int>{0, 0, 1, 1, 2, 2}));
  // Welded, A and B are one 2x1 rectangle (6 rim vertices), C another (4).
  const auto loops = BoundaryLoops(m.positions, m.indices);
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_EQ(loops[0], (std::vector<std::uint32_t>{0, 1, 2, 3, 5, 6}));
  EXPECT_EQ(loops[1], (std::vector<std::uint32_t>{8, 9, 10, 11}));
}

}  // namespace
}  // namespace avp::gltf

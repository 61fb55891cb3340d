#include "avpuppet/gltf/mesh_topology.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <unordered_map>
#include <utility>

namespace avp::gltf {
namespace {

struct PositionKey {
  std::uint32_t x, y, z;
  bool operator==(const PositionKey&) const = default;
};

PositionKey KeyOf(const Vec3& p) {
  PositionKey k{};
  // +0.0f so that -0 and +0 are one position.
  const float c[3] = {p.x + 0.0f, p.y + 0.0f, p.z + 0.0f};
  std::memcpy(&k.x, &c[0], 4);
  std::memcpy(&k.y, &c[1], 4);
  std::memcpy(&k.z, &c[2], 4);
  return k;
}

struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    return (static_cast<std::size_t>(k.x) * 73856093u) ^
           (static_cast<std::size_t>(k.y) * 19349663u) ^
           (static_cast<std::size_t>(k.z) * 83492791u);
  }
};

int Find(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] =
        parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

void Unite(std::vector<int>& parent, int a, int b) {
  a = Find(parent, a);
  b = Find(parent, b);
  if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
}

// The open edges (welded), grouped by connected loop.
std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> OpenEdgesByLoop(
    std::span<const Vec3> positions, std::span<const std::uint32_t> indices) {
  const std::vector<std::uint32_t> rep = PositionRepresentatives(positions);
  std::unordered_map<std::uint64_t, int> uses;  // (low << 32 | high) -> triangles
  uses.reserve(indices.size());
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = rep[indices[t + static_cast<std::size_t>(k)]];
      const std::uint32_t b = rep[indices[t + static_cast<std::size_t>((k + 1) % 3)]];
      if (a == b) continue;
      ++uses[(static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b)];
    }
  }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> open;
  for (const auto& [edge, n] : uses) {
    if (n == 1)
      open.emplace_back(static_cast<std::uint32_t>(edge >> 32), static_cast<std::uint32_t>(edge));
  }
  std::sort(open.begin(), open.end());
  std::vector<int> parent(positions.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& [a, b] : open) Unite(parent, static_cast<int>(a), static_cast<int>(b));
  std::map<int, std::vector<std::pair<std::uint32_t, std::uint32_t>>> by_root;
  for (const auto& edge : open) by_root[Find(parent, static_cast<int>(edge.first))].push_back(edge);
  std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> loops;
  for (auto& [root, edges] : by_root) loops.push_back(std::move(edges));
  return loops;
}

}  // namespace

std::vector<std::uint32_t> PositionRepresentatives(std::span<const Vec3> positions) {
  std::unordered_map<PositionKey, std::uint32_t, PositionHash> first;
  first.reserve(positions.size());
  std::vector<std::uint32_t> rep(positions.size());
  for (std::size_t v = 0; v < positions.size(); ++v) {
    rep[v] = first.try_emplace(KeyOf(positions[v]), static_cast<std::uint32_t>(v)).first->second;
  }
  return rep;
}

std::vector<std::vector<std::uint32_t>> BoundaryLoops(std::span<const Vec3> positions,
                                                      std::span<const std::uint32_t> indices) {
  std::vector<std::vector<std::uint32_t>> loops;
  for (const auto& edges : OpenEdgesByLoop(positions, indices)) {
    std::vector<std::uint32_t> vertices;
    for (const auto& [a, b] : edges) {
      vertices.push_back(a);
      vertices.push_back(b);
    }
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    loops.push_back(std::move(vertices));
  }
  return loops;
}

std::vector<std::array<Vec3, 3>> CapLoops(std::span<const Vec3> positions,
                                          std::span<const std::uint32_t> indices) {
  std::vector<std::array<Vec3, 3>> cap;
  for (const auto& edges : OpenEdgesByLoop(positions, indices)) {
    Vec3 centre;
    for (const auto& [a, b] : edges) {
      for (const std::uint32_t v : {a, b}) {
        centre.x += positions[v].x;
        centre.y += positions[v].y;
        centre.z += positions[v].z;
      }
    }
    const auto n = static_cast<float>(2 * edges.size());
    centre = {centre.x / n, centre.y / n, centre.z / n};
    for (const auto& [a, b] : edges) cap.push_back({centre, positions[a], positions[b]});
  }
  return cap;
}

std::vector<int> TriangleIslands(std::span<const std::uint32_t> indices, std::size_t vertex_count,
                                 int* count) {
  std::vector<int> parent(vertex_count);
  std::iota(parent.begin(), parent.end(), 0);
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    Unite(parent, static_cast<int>(indices[t]), static_cast<int>(indices[t + 1]));
    Unite(parent, static_cast<int>(indices[t]), static_cast<int>(indices[t + 2]));
  }
  std::unordered_map<int, int> number;
  std::vector<int> island(indices.size() / 3);
  for (std::size_t t = 0; t < island.size(); ++t) {
    const int root = Find(parent, static_cast<int>(indices[3 * t]));
    island[t] = number.try_emplace(root, static_cast<int>(number.size())).first->second;
  }
  if (count != nullptr) *count = static_cast<int>(number.size());
  return island;
}

ClosedSurface::ClosedSurface(std::vector<std::array<Vec3, 3>> triangles)
    : triangles_(std::move(triangles)) {
  if (triangles_.empty()) return;
  float max_x = -1e30f, max_z = -1e30f;
  min_x_ = min_z_ = 1e30f;
  for (const auto& t : triangles_) {
    for (const Vec3& p : t) {
      min_x_ = std::min(min_x_, p.x);
      min_z_ = std::min(min_z_, p.z);
      max_x = std::max(max_x, p.x);
      max_z = std::max(max_z, p.z);
    }
  }
  // About as many cells as triangles.
  const float area = std::max((max_x - min_x_) * (max_z - min_z_), 1e-30f);
  cell_ = std::max(std::sqrt(area / static_cast<float>(triangles_.size())), 1e-9f);
  nx_ = std::max(1, static_cast<int>((max_x - min_x_) / cell_) + 1);
  nz_ = std::max(1, static_cast<int>((max_z - min_z_) / cell_) + 1);
  const auto cell_range = [&](const std::array<Vec3, 3>& t, int& x0, int& x1, int& z0, int& z1) {
    const float lo_x = std::min({t[0].x, t[1].x, t[2].x}),
                hi_x = std::max({t[0].x, t[1].x, t[2].x});
    const float lo_z = std::min({t[0].z, t[1].z, t[2].z}),
                hi_z = std::max({t[0].z, t[1].z, t[2].z});
    x0 = std::clamp(static_cast<int>((lo_x - min_x_) / cell_), 0, nx_ - 1);
    x1 = std::clamp(static_cast<int>((hi_x - min_x_) / cell_), 0, nx_ - 1);
    z0 = std::clamp(static_cast<int>((lo_z - min_z_) / cell_), 0, nz_ - 1);
    z1 = std::clamp(static_cast<int>((hi_z - min_z_) / cell_), 0, nz_ - 1);
  };
  std::vector<std::uint32_t> counts(static_cast<std::size_t>(nx_ * nz_) + 1, 0);
  for (const auto& t : triangles_) {
    int x0, x1, z0, z1;
    cell_range(t, x0, x1, z0, z1);
    for (int z = z0; z <= z1; ++z)
      for (int x = x0; x <= x1; ++x) ++counts[static_cast<std::size_t>(z * nx_ + x)];
  }
  cell_start_.assign(counts.size(), 0);
  for (std::size_t c = 1; c < counts.size(); ++c)
    cell_start_[c] = cell_start_[c - 1] + counts[c - 1];
  cell_triangles_.resize(cell_start_.back());
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t i = 0; i < triangles_.size(); ++i) {
    int x0, x1, z0, z1;
    cell_range(triangles_[i], x0, x1, z0, z1);
    for (int z = z0; z <= z1; ++z)
      for (int x = x0; x <= x1; ++x)
        cell_triangles_[fill[static_cast<std::size_t>(z * nx_ + x)]++] =
            static_cast<std::uint32_t>(i);
  }
}

int ClosedSurface::Crossings(const Vec3& point) const {
  if (triangles_.empty()) return 0;
  // Off the exact coordinates shared by vertices and edges, so that the ray never grazes an edge
  // (two triangles would both count it, or neither).
  const double px = point.x + 3.1e-7 * cell_ + 1.7e-9;
  const double pz = point.z + 2.3e-7 * cell_ + 1.3e-9;
  const int cx = static_cast<int>((px - min_x_) / cell_);
  const int cz = static_cast<int>((pz - min_z_) / cell_);
  if (cx < 0 || cz < 0 || cx >= nx_ || cz >= nz_) return 0;
  const std::size_t c = static_cast<std::size_t>(cz * nx_ + cx);
  int crossings = 0;
  for (std::uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
    const auto& t = triangles_[cell_triangles_[k]];
    // Barycentric coordinates of (px, pz) in the triangle's x-z projection.
    const double ax = t[0].x, az = t[0].z, bx = t[1].x, bz = t[1].z, qx = t[2].x, qz = t[2].z;
    const double d = (bz - qz) * (ax - qx) + (qx - bx) * (az - qz);
    if (d == 0.0) continue;  // seen edge-on from below
    const double l0 = ((bz - qz) * (px - qx) + (qx - bx) * (pz - qz)) / d;
    const double l1 = ((qz - az) * (px - qx) + (ax - qx) * (pz - qz)) / d;
    const double l2 = 1.0 - l0 - l1;
    if (l0 < 0 || l1 < 0 || l2 < 0) continue;
    const double y = l0 * t[0].y + l1 * t[1].y + l2 * t[2].y;
    if (y > point.y) ++crossings;
  }
  return crossings;
}

bool ClosedSurface::Contains(const Vec3& p) const { return Crossings(p) % 2 == 1; }

}  // namespace avp::gltf

// The shape of a triangle primitive as an avatar rig needs it: which vertices are copies of one
// point (glTF splits a vertex wherever its texture coordinates do), where the surface is open,
// which triangles form one piece, and whether a point lies inside a closed surface.
//
// All of it works on positions as given (mesh or world frame, the caller's choice) and compares
// them exactly: the copies a converter writes for UV seams or for a rim shared by two primitives
// carry the same coordinates bit for bit. Pure functions, thread safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "avpuppet/gltf/avatar_asset.h"

namespace avp::gltf {

// For every vertex, the lowest index of a vertex at exactly the same position (itself if none).
std::vector<std::uint32_t> PositionRepresentatives(std::span<const Vec3> positions);

// The open edges of a triangle list: edges used by one triangle only, the vertices welded by
// position first (so a UV seam is not an edge of the surface). Each loop is the set of vertices
// (representatives, ascending) of one connected run of open edges: a hole's rim.
std::vector<std::vector<std::uint32_t>> BoundaryLoops(std::span<const Vec3> positions,
                                                      std::span<const std::uint32_t> indices);

// The pieces of a triangle list as stored: triangles sharing a vertex index belong to one piece.
// A UV seam cuts the surface into pieces; a piece is a texture island. Returns the piece of every
// triangle, numbered from 0 in the order of their first triangle; `count` receives how many.
std::vector<int> TriangleIslands(std::span<const std::uint32_t> indices, std::size_t vertex_count,
                                 int* count);

// A closed triangle surface (any winding) for inside tests: a point is inside when a ray from it
// crosses the surface an odd number of times. The ray runs along +y through a grid of the
// triangles' x-z boxes, so a test costs the few triangles above the point; the point is nudged
// by a fixed sub-micrometre amount off the exact vertex and edge coordinates a mesh shares.
// A surface with holes gives no meaningful answer near them.
class ClosedSurface {
 public:
  explicit ClosedSurface(std::vector<std::array<Vec3, 3>> triangles);
  bool Contains(const Vec3& p) const;
  // How many times the +y ray from p crosses the surface.
  int Crossings(const Vec3& p) const;

 private:
  std::vector<std::array<Vec3, 3>> triangles_;
  float min_x_ = 0, min_z_ = 0, cell_ = 1;
  int nx_ = 0, nz_ = 0;
  std::vector<std::uint32_t> cell_start_;  // nx_ * nz_ + 1 offsets into cell_triangles_
  std::vector<std::uint32_t> cell_triangles_;
};

// The triangles that close each loop of BoundaryLoops: a fan from the loop's centroid to each of
// its open edges, so that the surface plus the fans is closed where the loops were.
std::vector<std::array<Vec3, 3>> CapLoops(std::span<const Vec3> positions,
                                          std::span<const std::uint32_t> indices);

}  // namespace avp::gltf

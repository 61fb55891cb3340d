// Simple meshes for tests, benchmarks and the avatar's round parts (eyeballs).
#pragma once

#include <array>

#include "avpuppet/render/renderer.h"

namespace avp::render {

// A unit sphere centred on the origin, latitude-longitude tessellated: `rings` bands from pole
// to pole (>= 2) and `segments` around (>= 3), giving 2 * segments * (rings - 1) triangles and
// outward unit normals, all vertices of one colour (linear RGBA). Place and size it with a
// DrawItem's model matrix. Counter-clockwise seen from outside. Throws std::invalid_argument
// on too few rings or segments.
Mesh MakeSphere(int rings, int segments, const std::array<float, 4>& color);

// world_from_model for a uniform scale, then a translation.
Mat4 ScaleTranslate(float scale, const Vec3& translation);

}  // namespace avp::render

#include "avpuppet/render/primitives.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace avp::render {

Mesh MakeSphere(int rings, int segments, const std::array<float, 4>& color) {
  if (rings < 2 || segments < 3) {
    throw std::invalid_argument("a sphere needs at least 2 rings and 3 segments, got " +
                                std::to_string(rings) + " and " + std::to_string(segments));
  }
  Mesh mesh;
  // (rings + 1) rows of latitude from the north pole (+y) down, (segments + 1) columns with the
  // seam duplicated so that every row is a plain strip; the poles are repeated per column.
  const int columns = segments + 1;
  mesh.vertices.reserve(static_cast<std::size_t>((rings + 1) * columns));
  for (int row = 0; row <= rings; ++row) {
    const double theta = std::numbers::pi * row / rings;
    for (int column = 0; column < columns; ++column) {
      // phi = 0 faces +z; it grows towards +x, so rows run left to right seen from +z.
      const double phi = 2.0 * std::numbers::pi * column / segments;
      const auto x = static_cast<float>(std::sin(theta) * std::sin(phi));
      const auto y = static_cast<float>(std::cos(theta));
      const auto z = static_cast<float>(std::sin(theta) * std::cos(phi));
      mesh.vertices.push_back({{x, y, z}, {x, y, z}, {color[0], color[1], color[2], color[3]}});
    }
  }
  mesh.indices.reserve(static_cast<std::size_t>(6 * segments * (rings - 1)));
  for (int row = 0; row < rings; ++row) {
    for (int column = 0; column < segments; ++column) {
      const auto top_left = static_cast<std::uint32_t>(row * columns + column);
      const auto top_right = top_left + 1;
      const auto bottom_left = top_left + static_cast<std::uint32_t>(columns);
      const auto bottom_right = bottom_left + 1;
      // The pole rows collapse one triangle of each quad to a point: leave it out.
      if (row != rings - 1)
        mesh.indices.insert(mesh.indices.end(), {top_left, bottom_left, bottom_right});
      if (row != 0) mesh.indices.insert(mesh.indices.end(), {top_left, bottom_right, top_right});
    }
  }
  return mesh;
}

Mat4 ScaleTranslate(float scale, const Vec3& translation) {
  return {scale,          0, 0, 0, 0, scale, 0, 0, 0, 0, scale, 0, translation[0], translation[1],
          translation[2], 1};
}

}  // namespace avp::render

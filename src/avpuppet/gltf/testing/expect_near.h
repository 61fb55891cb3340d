// Test-only: GoogleTest expectations on the glTF stage's vectors.
#pragma once

#include <gtest/gtest.h>

#include "avpuppet/gltf/avatar_asset.h"

namespace avp::gltf::testing {

inline void ExpectNear(const Vec3& a, const Vec3& b, float tolerance = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

}  // namespace avp::gltf::testing

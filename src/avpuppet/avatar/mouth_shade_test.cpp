#include "avpuppet/avatar/mouth_shade.h"

#include <gtest/gtest.h>

#include <vector>

namespace avp::avatar {
namespace {

// A mouth 50 mm wide whose inner edge is at z = 100, open `gap` mm about y = 0.
MouthAperture Open(double gap) {
  const std::vector<gltf::Vec3> edge = {{-25, 0, 99},
                                        {0, static_cast<float>(gap / 2), 101},
                                        {25, 0, 99},
                                        {0, static_cast<float>(-gap / 2), 101}};
  return ApertureOf(edge);
}

TEST(MouthShade, ApertureIsTheInnerEdgesBoxAndMeanDepth) {
  const MouthAperture a = Open(10);
  EXPECT_DOUBLE_EQ(a.centre_x, 0);
  EXPECT_DOUBLE_EQ(a.half_width, 25);
  EXPECT_DOUBLE_EQ(a.top, 5);
  EXPECT_DOUBLE_EQ(a.bottom, -5);
  EXPECT_DOUBLE_EQ(a.gap(), 10);
  EXPECT_DOUBLE_EQ(a.front_z, 100);
  EXPECT_THROW(ApertureOf({}), std::invalid_argument);
}

TEST(MouthShade, TheFrontTeethAreLitAndTheBackOfTheMouthIsDark) {
  const MouthShadeOptions o;
  const MouthAperture a = Open(10);
  // In front of the edge and just behind it (the front teeth): the face's light.
  EXPECT_DOUBLE_EQ(MouthLight({0, 0, 103}, a, o), 1.0);
  EXPECT_DOUBLE_EQ(MouthLight({0, 0, static_cast<float>(100 - o.clear_mm)}, a, o), 1.0);
  // Deeper, darker, down to the floor.
  const double tongue = MouthLight({0, -3, 88}, a, o);
  const double throat = MouthLight({0, 0, 40}, a, o);
  EXPECT_LT(tongue, 0.5);
  EXPECT_GT(tongue, throat);
  EXPECT_NEAR(throat, o.floor, 1e-4);
  // Behind the cheek (beside the opening) or under the lower lip: darker than straight behind it.
  EXPECT_LT(MouthLight({35, 0, 97}, a, o), MouthLight({0, 0, 97}, a, o));
  EXPECT_LT(MouthLight({0, -9, 97}, a, o), MouthLight({0, 0, 97}, a, o));
}

TEST(MouthShade, AWiderOpeningLetsTheLightInDeeper) {
  const gltf::Vec3 tongue = {0, 0, 90};
  EXPECT_LT(MouthLight(tongue, Open(2)), MouthLight(tongue, Open(8)));
  EXPECT_LT(MouthLight(tongue, Open(8)), MouthLight(tongue, Open(16)));
}

}  // namespace
}  // namespace avp::avatar

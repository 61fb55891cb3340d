// PaintFace on a face drawn in millimetres: the lips inside the outer lip contour, the brows in a
// band under each brow's landmark line narrowing to the tail, nothing behind the face or elsewhere.
#include "avpuppet/avatar/face_paint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "avpuppet/core/types.h"
#include "avpuppet/render/renderer.h"

namespace avp::avatar {
namespace {

// The ICT face's landmarks where it matters (mm, +Y up, facing +Z): the outer lip contour an
// ellipse 50 x 20 mm about (0, -56) at z 110; the brows rising from their tails at x = +-58 to
// their inner ends at x = +-12, at z 100; the rest far away, behind the face.
std::vector<gltf::Vec3> Landmarks() {
  std::vector<gltf::Vec3> l(kLandmarkCount, gltf::Vec3{0, 0, -200});
  for (int k = 0; k < 12; ++k) {
    const double a = std::numbers::pi - 2 * std::numbers::pi * k / 12;  // from the right corner
    l[static_cast<std::size_t>(landmark::kOuterLipFirst + k)] = {
        static_cast<float>(25 * std::cos(a)), static_cast<float>(-56 + 10 * std::sin(a)), 110};
  }
  const float xs[5] = {-58, -49, -38, -24, -12};
  const float ys[5] = {30, 37, 40, 40, 37};
  for (int k = 0; k < 5; ++k) {
    l[static_cast<std::size_t>(landmark::kRightBrowFirst + k)] = {xs[k], ys[k], 100};
    l[static_cast<std::size_t>(landmark::kLeftBrowLast - k)] = {-xs[k], ys[k], 100};
  }
  return l;
}

const std::array<float, 3> kSkinSrgb = {224, 172, 150};  // the ICT face's skin
const std::array<float, 3> kSkin = {render::LinearFromSrgb(224 / 255.0f),
                                    render::LinearFromSrgb(172 / 255.0f),
                                    render::LinearFromSrgb(150 / 255.0f)};

// The painted colour, sRGB 0..255, of one vertex.
std::array<float, 3> Painted(const gltf::Vec3& at, const FacePaintOptions& options = {}) {
  const auto f = PaintFace({at}, Landmarks(), kSkin, 1.0, options)[0];
  std::array<float, 3> out{};
  for (int c = 0; c < 3; ++c) out[c] = 255 * render::SrgbFromLinear(kSkin[c] * f[c]);
  return out;
}

void ExpectColour(const std::array<float, 3>& got, const std::array<float, 3>& want,
                  const char* where) {
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1.0) << where << " channel " << c;
}

TEST(FacePaint, LipsInsideTheOuterContourFadingAcrossTheBorder) {
  const FacePaintOptions o;
  ExpectColour(Painted({0, -56, 112}), o.lip_srgb, "lips' middle");
  ExpectColour(Painted({22, -56, 100}), o.lip_srgb, "near the left corner");
  // The upper lip's border at x = 0 is at y = -46: 1.2 mm feather centred on it.
  ExpectColour(Painted({0, -46.8f, 112}), o.lip_srgb, "0.8 mm inside");
  ExpectColour(Painted({0, -45.2f, 112}), kSkinSrgb, "0.8 mm outside");
  const std::array<float, 3> border = Painted({0, -46, 112});
  EXPECT_GT(border[1], o.lip_srgb[1] + 5);
  EXPECT_LT(border[1], kSkinSrgb[1] - 5);
  ExpectColour(Painted({0, -40, 110}), kSkinSrgb, "above the lips");
  ExpectColour(Painted({30, -56, 100}), kSkinSrgb, "beside a corner");
  // In the same place seen from the front, but behind the face.
  ExpectColour(Painted({0, -56, 80}), kSkinSrgb, "inside the head");
}

TEST(FacePaint, BrowsUnderTheirLineNarrowingToTheTail) {
  const FacePaintOptions o;
  const auto brow_at = [&](double coverage) {
    std::array<float, 3> c{};
    for (int k = 0; k < 3; ++k) {
      const double s = render::LinearFromSrgb(kSkinSrgb[k] / 255.0f);
      const double b = render::LinearFromSrgb(o.brow_srgb[k] / 255.0f);
      c[k] = 255 * render::SrgbFromLinear(static_cast<float>((1 - coverage) * s + coverage * b));
    }
    return c;
  };
  const std::array<float, 3> full = brow_at(o.brow_coverage);
  ASSERT_EQ(o.brow_top_mm, -5.0);
  // Near the inner end the line is at y = 38.5 and the band 6.5 mm thick from 5 mm under it:
  // 8 mm under the line is brow, on both sides of the face.
  ExpectColour(Painted({-18, 30.5f, 102}), full, "right brow, inner part");
  ExpectColour(Painted({18, 30.5f, 102}), full, "left brow, inner part");
  ExpectColour(Painted({-18, 36.5f, 102}), kSkinSrgb, "2 mm under the line");
  ExpectColour(Painted({-18, 24.5f, 102}), kSkinSrgb, "14 mm under the line");
  // Towards the tail (line at y = 37.5) it is about 4 mm thick: 7 mm under the line is brow,
  // 11 mm skin.
  ExpectColour(Painted({-47, 30.5f, 102}), full, "in the tail");
  ExpectColour(Painted({-47, 26.5f, 102}), kSkinSrgb, "under the tail");
  // Past the inner end and behind the face: skin.
  ExpectColour(Painted({-8, 31, 102}), kSkinSrgb, "between the brows");
  ExpectColour(Painted({-18, 30.5f, 70}), kSkinSrgb, "inside the head");
  // Coverage scales the hair's share.
  FacePaintOptions half = o;
  half.brow_coverage = 0.4;
  ExpectColour(Painted({-18, 30.5f, 102}, half), brow_at(0.4), "coverage 0.4");
}

TEST(FacePaint, NothingWithoutAll68Landmarks) {
  const std::vector<gltf::Vec3> points = {{0, -56, 112}, {-18, 30.5f, 102}};
  for (const auto& f : PaintFace(points, {}, kSkin, 1.0)) {
    EXPECT_EQ(f, (std::array<float, 3>{1, 1, 1}));
  }
}

}  // namespace
}  // namespace avp::avatar

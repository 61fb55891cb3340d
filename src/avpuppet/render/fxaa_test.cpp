// FXAA on synthetic images: flat regions and pixels away from edges are left exactly as they are;
// a stair-stepped edge comes out nearer the edge's true coverage.
#include "avpuppet/render/fxaa.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace avp::render {
namespace {

// A dark shape below the line y = y0 + slope x, light above; pixel (x, y) is dark when its
// centre is below the line (aliased), or by the share of it below the line (`coverage`, from
// 16 x 16 sub-samples).
Image Edge(int w, int h, double y0, double slope, bool coverage) {
  Image image(w, h, 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double dark = 0;
      if (coverage) {
        for (int i = 0; i < 16; ++i)
          for (int j = 0; j < 16; ++j)
            dark += (y + (j + 0.5) / 16.0) > y0 + slope * (x + (i + 0.5) / 16.0);
        dark /= 256;
      } else {
        dark = (y + 0.5) > y0 + slope * (x + 0.5);
      }
      const auto v = std::uint8_t(std::lround(230 - 200 * dark));
      std::uint8_t* p = image.row(y) + 3 * x;
      p[0] = v, p[1] = v, p[2] = v;
    }
  return image;
}

double RmsDifference(const Image& a, const Image& b) {
  double sum = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int i = 0; i < 3 * a.width(); ++i) {
      const double d = double(a.row(y)[i]) - double(b.row(y)[i]);
      sum += d * d;
    }
  return std::sqrt(sum / (3.0 * a.width() * a.height()));
}

TEST(Fxaa, FlatImagesAndPixelsAwayFromEdgesStayAsTheyAre) {
  Image flat(32, 24, 3);
  std::fill(flat.data(), flat.data() + 32 * 24 * 3, std::uint8_t(117));
  Image filtered = flat;
  Fxaa(filtered);
  EXPECT_EQ(RmsDifference(flat, filtered), 0.0);

  const Image edge = Edge(64, 48, 20.0, 0.2, false);
  Image smoothed = edge;
  Fxaa(smoothed);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const double line = 20.0 + 0.2 * (x + 0.5);
      if (std::abs(y + 0.5 - line) < 3) continue;
      ASSERT_EQ(smoothed.row(y)[3 * x], edge.row(y)[3 * x]) << x << "," << y;
    }
}

TEST(Fxaa, StairStepsComeNearerTheEdgesCoverage) {
  for (const double slope : {0.2, -0.35, 3.0}) {
    const Image aliased = Edge(96, 72, slope > 1 ? -100.0 : 30.0, slope, false);
    const Image truth = Edge(96, 72, slope > 1 ? -100.0 : 30.0, slope, true);
    Image smoothed = aliased;
    Fxaa(smoothed);
    const double before = RmsDifference(aliased, truth), after = RmsDifference(smoothed, truth);
    EXPECT_LT(after, 0.7 * before) << "slope " << slope << ": " << before << " -> " << after;
  }
}

TEST(Fxaa, OtherImagesAreLeftAlone) {
  Image grey(16, 16, 1);
  grey.row(8)[8] = 255;
  Image copy = grey;
  Fxaa(copy);
  EXPECT_EQ(copy.row(8)[8], 255);
}

}  // namespace
}  // namespace avp::render

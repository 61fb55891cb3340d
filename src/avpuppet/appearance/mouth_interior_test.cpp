// MouthInteriorShown on a drawn mouth: lip-coloured lips on skin, between the inner lips either
// lip (shut), the mouth's dark inside or teeth (open).
#include "avpuppet/appearance/mouth_interior.h"

#include <gtest/gtest.h>

#include <cmath>

namespace avp::appearance {
namespace {

struct Colour {
  std::uint8_t b, g, r;
};
constexpr Colour kSkin{150, 172, 224}, kLip{106, 110, 188}, kDark{30, 25, 40},
    kTeeth{225, 232, 236}, kCrease{80, 80, 140};

void Fill(Image& image, int x0, int x1, int y0, int y1, Colour c) {
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      std::uint8_t* p = image.row(y) + 3 * x;
      p[0] = c.b, p[1] = c.g, p[2] = c.r;
    }
}

// A 200 x 120 face patch: lips 70..130 x 48..72, inner lips from x 75 to 125, the upper at y
// `upper` and the lower at `lower` between the inner corners (at y 60).
struct Mouth {
  Image image{200, 120, 3};
  Shape68 landmarks;
  Mouth(double upper, double lower, Colour between) {
    Fill(image, 0, 199, 0, 119, kSkin);
    Fill(image, 70, 130, 48, 72, kLip);
    if (lower - upper >= 2)
      Fill(image, 76, 124, int(std::ceil(upper)) + 1, int(std::floor(lower)) - 1, between);
    else
      Fill(image, 76, 124, 60, 60, kCrease);  // the line where shut lips meet
    for (int i = 0; i < kLandmarkCount; ++i) landmarks[i] = {100, 30};  // elsewhere on the face
    const double outer[12][2] = {{70, 60},  {80, 52},  {90, 49},  {100, 50}, {110, 49}, {120, 52},
                                 {130, 60}, {120, 68}, {110, 71}, {100, 71}, {90, 71},  {80, 68}};
    for (int k = 0; k < 12; ++k) landmarks[48 + k] = {outer[k][0], outer[k][1]};
    landmarks[60] = {75, 60};
    landmarks[64] = {125, 60};
    landmarks[61] = {88, upper}, landmarks[62] = {100, upper}, landmarks[63] = {112, upper};
    landmarks[65] = {112, lower}, landmarks[66] = {100, lower}, landmarks[67] = {88, lower};
  }
};

TEST(MouthInterior, ShutLipsShowNothingOpenOnesTheirInsideOrTeeth) {
  EXPECT_EQ(MouthInteriorShown(Mouth(60, 60, kLip).image, Mouth(60, 60, kLip).landmarks), 0.0);
  // Open 8 px, the inside dark over rows 57-63: 7 pixels in every column read.
  const Mouth open(56, 64, kDark);
  EXPECT_NEAR(MouthInteriorShown(open.image, open.landmarks), 7.0, 1e-9);
  const Mouth teeth(56, 64, kTeeth);
  EXPECT_NEAR(MouthInteriorShown(teeth.image, teeth.landmarks), 7.0, 1e-9);
  // Tracked points a few pixels apart over lips that meet (a pressed /b/): still shut.
  Mouth pressed(60, 60, kLip);
  pressed.landmarks[61].y = pressed.landmarks[62].y = pressed.landmarks[63].y = 58.5;
  pressed.landmarks[65].y = pressed.landmarks[66].y = pressed.landmarks[67].y = 61.5;
  EXPECT_EQ(MouthInteriorShown(pressed.image, pressed.landmarks), 0.0);
  // A tongue as pink as the lips between parted ones reads as shut: face_mapping.h only takes
  // the pixels' word where the tracked points are near each other.
  const Mouth tongue(56, 64, kLip);
  EXPECT_EQ(MouthInteriorShown(tongue.image, tongue.landmarks), 0.0);
}

TEST(MouthInterior, NotMeasuredOutsideTheImageOnGreyImagesOrANarrowMouth) {
  Mouth m(56, 64, kDark);
  Shape68 off = m.landmarks;
  off[54].x = 199.5;
  EXPECT_TRUE(std::isnan(MouthInteriorShown(m.image, off)));
  EXPECT_TRUE(std::isnan(MouthInteriorShown(Image(200, 120, 1), m.landmarks)));
  Shape68 narrow = m.landmarks;
  narrow[60].x = 99, narrow[64].x = 101;
  EXPECT_TRUE(std::isnan(MouthInteriorShown(m.image, narrow)));
}

}  // namespace
}  // namespace avp::appearance

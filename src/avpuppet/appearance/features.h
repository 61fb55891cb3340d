// Appearance features: what landmarks cannot see, read from the pixels. Each region (an eye,
// the inside of the mouth) is cut out of the frame in a face-normalised frame - centred on
// landmarks that do not move with the state being measured, scaled by the face's size and
// rotated by its roll - so the same face state gives the same patch at any distance or tilt.
// The patch's 2D DCT, its top-left block without the DC term, is the feature vector
// (paper sections 2.4 and 2.5).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "avpuppet/core/types.h"

namespace avp::appearance {

// The subject's own left and right: eye_l is the eye on the image's right (dlib points 42-47).
enum class Region { kEyeLeft, kEyeRight, kMouth };
constexpr int kRegionCount = 3;
std::string_view RegionName(Region region);  // "eye_l", "eye_r", "mouth"
// Throws std::invalid_argument for an unknown name.
Region ParseRegion(std::string_view name);

struct RegionOptions {
  double width_units = 0.0;  // the patch's width in head units (outer eye corners 100 apart)
  int patch_width = 0;       // normalised patch, pixels (square pixels: the height in units
  int patch_height = 0;      // is patch_height * width_units / patch_width)
  int block = 0;             // keep the block x block top-left DCT coefficients, minus DC
  // Smallest height the region may have in the source image, pixels: below it the frame's
  // features are not computed (the face is too small).
  double min_source_height = 0.0;
  int Coefficients() const { return block * block - 1; }
};

struct FeatureOptions {
  // Eyes: greyscale, 60 x 37.5 head units around the eye corners' midpoint, lid to brow
  // excluded; 224 coefficients as in the paper.
  RegionOptions eye{60.0, 32, 20, 15, 15.0};
  // Mouth: red channel, 70 x 49 head units around the mouth corners' midpoint, vertically at
  // the middle of the inner lips; 168 coefficients as in the paper.
  RegionOptions mouth{70.0, 40, 28, 13, 13.0};
  // Scale each patch to unit standard deviation before the DCT, so lighting contrast does not
  // enter the features (the DC term, dropped, carries the brightness).
  bool normalise_contrast = true;
  const RegionOptions& For(Region region) const { return region == Region::kMouth ? mouth : eye; }
};

// Where a region's patch comes from: patch pixel (u, v) (centres at u + 0.5) maps to image
// point origin + u * axis_u + v * axis_v. The left eye's patch is mirrored (axis_u points to the
// image's left), so both eyes look alike to one eyelid map.
struct CropGeometry {
  Point2 origin;
  Point2 axis_u;
  Point2 axis_v;
  double SourceHeight(int patch_height) const;  // pixels in the image
};

// A patch of `options`' size centred on `centre`, its rows along the unit vector `direction`,
// spanning `width` image pixels across; mirrored: the rows run against `direction`.
CropGeometry CenteredCrop(const Point2& centre, const Point2& direction, double width,
                          const RegionOptions& options, bool mirrored = false);

// The crop of `region` for a face with these landmarks.
CropGeometry RegionGeometry(const Shape68& shape, Region region, const RegionOptions& options);

// One region's features, or why there are none.
struct RegionFeatures {
  bool ok = false;
  std::string reason;  // when !ok: "leaves the image", "too small (9.8 px < 15 px)"
  std::vector<float> coefficients;
};

struct FaceFeatures {
  std::array<RegionFeatures, kRegionCount> regions;
  const RegionFeatures& operator[](Region r) const { return regions[static_cast<int>(r)]; }
};

// The normalised patch of one region as floats (greyscale for eyes, red channel for the mouth,
// 0..255), bilinear. Returns false (with `reason`) if the crop leaves the image or the face is
// too small.
bool CropPatch(const Image& image, const CropGeometry& geometry, Region region,
               const RegionOptions& options, std::vector<float>* patch, std::string* reason);

// A patch's features: contrast normalised if asked, then the DCT block without its DC term.
std::vector<float> PatchFeatures(std::vector<float> patch, const RegionOptions& options,
                                 bool normalise_contrast);

// Features of every region of one face.
FaceFeatures ExtractFeatures(const Image& image, const Shape68& shape,
                             const FeatureOptions& options);

}  // namespace avp::appearance

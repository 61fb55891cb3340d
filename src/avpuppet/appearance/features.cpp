#include "avpuppet/appearance/features.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "avpuppet/appearance/dct.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::appearance {
namespace {

Point2 Mid(const Point2& a, const Point2& b) { return {(a.x + b.x) / 2, (a.y + b.y) / 2}; }
double Length(const Point2& v) { return std::hypot(v.x, v.y); }

// The DCT for one region's patch, built once per size and block.
const PartialDct& DctFor(const RegionOptions& o) {
  thread_local std::vector<PartialDct> cache;
  for (const PartialDct& d : cache)
    if (d.rows() == o.patch_height && d.cols() == o.patch_width && d.block() == o.block) return d;
  cache.emplace_back(o.patch_height, o.patch_width, o.block);
  return cache.back();
}

}  // namespace

std::string_view RegionName(Region region) {
  switch (region) {
    case Region::kEyeLeft:
      return "eye_l";
    case Region::kEyeRight:
      return "eye_r";
    case Region::kMouth:
      return "mouth";
  }
  return "?";
}

Region ParseRegion(std::string_view name) {
  for (Region r : {Region::kEyeLeft, Region::kEyeRight, Region::kMouth})
    if (RegionName(r) == name) return r;
  throw std::invalid_argument("unknown region '" + std::string(name) +
                              "' (expected eye_l, eye_r or mouth)");
}

double CropGeometry::SourceHeight(int patch_height) const { return Length(axis_v) * patch_height; }

CropGeometry CenteredCrop(const Point2& centre, const Point2& direction, double width,
                          const RegionOptions& o, bool mirrored) {
  const double px = width / o.patch_width;  // image pixels per patch pixel
  const Point2 x = mirrored ? Point2{-direction.x, -direction.y} : direction;
  CropGeometry g;
  g.axis_u = {x.x * px, x.y * px};
  g.axis_v = {-direction.y * px, direction.x * px};  // down the face whether mirrored or not
  g.origin = {centre.x - g.axis_u.x * o.patch_width / 2 - g.axis_v.x * o.patch_height / 2,
              centre.y - g.axis_u.y * o.patch_width / 2 - g.axis_v.y * o.patch_height / 2};
  return g;
}

CropGeometry RegionGeometry(const Shape68& s, Region region, const RegionOptions& o) {
  // Head frame from the outer eye corners: they move with neither the lids nor the mouth.
  using namespace landmark;
  const Point2 across = s[kLeftEyeOuterCorner] - s[kRightEyeOuterCorner];
  const double eyes = Length(across);
  if (!(eyes > 1e-6)) throw std::invalid_argument("degenerate face: eye corners coincide");
  const Point2 x{across.x / eyes, across.y / eyes};  // towards the image's right
  const double width = eyes / 100.0 * o.width_units;
  switch (region) {
    case Region::kEyeRight:
      return CenteredCrop(Mid(s[kRightEyeOuterCorner], s[kRightEyeInnerCorner]), x, width, o);
    case Region::kEyeLeft:
      return CenteredCrop(Mid(s[kLeftEyeInnerCorner], s[kLeftEyeOuterCorner]), x, width, o, true);
    case Region::kMouth: {
      // Across: between the corners. Down: the middle of the inner lips, so the opening stays
      // centred however far the jaw drops.
      const Point2 corners = Mid(s[kRightMouthCorner], s[kLeftMouthCorner]);
      const Point2 inner = Mid(s[kInnerUpperLipMiddle], s[kInnerLowerLipMiddle]);
      const Point2 y{-x.y, x.x};
      const double down = (inner.x - corners.x) * y.x + (inner.y - corners.y) * y.y;
      return CenteredCrop({corners.x + down * y.x, corners.y + down * y.y}, x, width, o);
    }
  }
  throw std::invalid_argument("unknown region");
}

bool CropPatch(const Image& image, const CropGeometry& g, Region region, const RegionOptions& o,
               std::vector<float>* patch, std::string* reason) {
  const double height = g.SourceHeight(o.patch_height);
  if (height < o.min_source_height) {
    char text[96];
    std::snprintf(text, sizeof text, "too small (%.1f px < %.0f px)", height, o.min_source_height);
    *reason = text;
    return false;
  }
  // The four outer corners of the patch must lie inside the image.
  for (double u : {0.0, double(o.patch_width)})
    for (double v : {0.0, double(o.patch_height)}) {
      const double px = g.origin.x + u * g.axis_u.x + v * g.axis_v.x;
      const double py = g.origin.y + u * g.axis_u.y + v * g.axis_v.y;
      if (px < -0.5 || py < -0.5 || px > image.width() - 0.5 || py > image.height() - 0.5) {
        *reason = "leaves the image";
        return false;
      }
    }
  // Patch pixel centre (u, v) sits at origin + (u + 0.5) axis_u + (v + 0.5) axis_v.
  const cv::Matx23d map(g.axis_u.x, g.axis_v.x, g.origin.x + 0.5 * (g.axis_u.x + g.axis_v.x),
                        g.axis_u.y, g.axis_v.y, g.origin.y + 0.5 * (g.axis_u.y + g.axis_v.y));
  const cv::Mat source = video::AsMat(image);
  cv::Mat warped;
  cv::warpAffine(source, warped, map, cv::Size(o.patch_width, o.patch_height),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  cv::Mat channel;
  if (warped.channels() == 1)
    channel = warped;
  else if (region == Region::kMouth)
    cv::extractChannel(warped, channel, 2);  // red: lips and tongue against teeth and cavity
  else
    cv::cvtColor(warped, channel, cv::COLOR_BGR2GRAY);
  patch->resize(static_cast<std::size_t>(o.patch_width) * static_cast<std::size_t>(o.patch_height));
  for (int r = 0; r < o.patch_height; ++r)
    for (int c = 0; c < o.patch_width; ++c)
      (*patch)[static_cast<std::size_t>(r * o.patch_width + c)] = channel.at<std::uint8_t>(r, c);
  return true;
}

namespace {

RegionFeatures RegionFeaturesOf(const Image& image, const Shape68& shape, Region region,
                                const FeatureOptions& options) {
  const RegionOptions& o = options.For(region);
  RegionFeatures out;
  std::vector<float> patch;
  if (!CropPatch(image, RegionGeometry(shape, region, o), region, o, &patch, &out.reason))
    return out;
  out.coefficients = PatchFeatures(std::move(patch), o, options.normalise_contrast);
  out.ok = true;
  return out;
}

}  // namespace

std::vector<float> PatchFeatures(std::vector<float> patch, const RegionOptions& o,
                                 bool normalise_contrast) {
  if (normalise_contrast) {
    double mean = 0.0, squares = 0.0;
    for (float v : patch) mean += v;
    mean /= static_cast<double>(patch.size());
    for (float v : patch) squares += (v - mean) * (v - mean);
    const double sd = std::sqrt(squares / static_cast<double>(patch.size()));
    // A flat patch (a covered lens, a black frame) has no contrast to normalise.
    const double scale = sd > 1e-3 ? 1.0 / sd : 0.0;
    for (float& v : patch) v = static_cast<float>((v - mean) * scale);
  }
  return DctFor(o).Features(patch);
}

FaceFeatures ExtractFeatures(const Image& image, const Shape68& shape,
                             const FeatureOptions& options) {
  FaceFeatures f;
  for (Region r : {Region::kEyeLeft, Region::kEyeRight, Region::kMouth})
    f.regions[static_cast<int>(r)] = RegionFeaturesOf(image, shape, r, options);
  return f;
}

}  // namespace avp::appearance

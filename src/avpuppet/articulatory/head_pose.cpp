#include "avpuppet/articulatory/head_pose.h"

#include <cmath>
#include <stdexcept>

namespace avp::articulatory {

Camera Camera::ForImage(int width, int height) {
  Camera camera;
  camera.focal_px = 500.0 * width / 640.0;
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  return camera;
}

HeadPose PoseFromSimilarity(const Similarity2& head_to_image, double head_canthal_width,
                            const Camera& camera) {
  // One head unit is kOuterCanthalWidthMm / head_canthal_width mm and appears as `scale` px, so
  // at depth Z: scale = f * mm_per_unit / Z.
  const double mm_per_unit = kOuterCanthalWidthMm / head_canthal_width;
  HeadPose pose;
  pose.tz_mm = camera.focal_px * mm_per_unit / head_to_image.scale;
  pose.tx_mm = (head_to_image.tx - camera.cx) * pose.tz_mm / camera.focal_px;
  pose.ty_mm = (head_to_image.ty - camera.cy) * pose.tz_mm / camera.focal_px;
  pose.rz_rad = head_to_image.roll;
  return pose;
}

}  // namespace avp::articulatory

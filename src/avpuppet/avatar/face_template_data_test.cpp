// The head pose's 3D face template (articulatory/face_template.h) is the ICT face's 68 landmark
// vertices at rest, in the pose's head frame, about the avatar's neck pivot. This test is the
// command that regenerates it: on a mismatch (or with AVP_PRINT_FACE_TEMPLATE=1) it prints the
// table to paste into face_template.h.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "avpuppet/articulatory/face_template.h"
#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/core/data_dir.h"

namespace avp::avatar {
namespace {

namespace fs = std::filesystem;
using articulatory::kFaceTemplateMm;
using articulatory::Point3;

fs::path IctGlb() {
  const auto data = FindDataDir();
  const fs::path glb = data ? *data / "avatars" / "ict-face" / "ict-face.glb" : fs::path();
  return data && fs::exists(glb) ? glb : fs::path();
}

TEST(FaceTemplate, IsTheIctFacesRestLandmarksAboutItsNeckPivot) {
  if (IctGlb().empty()) {
    if (DataRequired()) FAIL() << "avatars/ict-face/ict-face.glb not found";
    GTEST_SKIP() << "avatars/ict-face/ict-face.glb not found";
  }
  const std::unique_ptr<GltfAvatar> ict = GltfAvatar::Load(IctGlb());
  ASSERT_TRUE(ict->has_landmarks());
  const gltf::Vec3 c = ict->neck_pivot();
  const double mm = 1.0 / ict->units_per_mm();
  // glTF (+Y up, facing +Z) to the camera's axes at rest (y down, z away from the camera).
  std::array<Point3, kLandmarkCount> want{};
  for (int id = 0; id < kLandmarkCount; ++id) {
    const gltf::Vec3 p = *ict->RestLandmark(id);
    want[static_cast<std::size_t>(id)] = {mm * (p.x - c.x), -mm * (p.y - c.y), -mm * (p.z - c.z)};
  }
  double worst = 0.0;
  for (int id = 0; id < kLandmarkCount; ++id) {
    const Point3 &a = want[static_cast<std::size_t>(id)], &b = kFaceTemplateMm[std::size_t(id)];
    worst = std::max(worst, std::hypot(a.x - b.x, a.y - b.y, a.z - b.z));
  }
  const char* print = std::getenv("AVP_PRINT_FACE_TEMPLATE");
  if (worst > 0.01 || (print && std::string(print) == "1")) {
    std::printf("inline constexpr std::array<Point3, kLandmarkCount> kFaceTemplateMm = {{\n");
    for (int id = 0; id < kLandmarkCount; ++id) {
      const Point3& p = want[static_cast<std::size_t>(id)];
      std::printf("    {%.2f, %.2f, %.2f},  // %d\n", p.x, p.y, p.z, id);
    }
    std::printf("}};\n");
  }
  // The table keeps two decimals: 0.005 mm per axis.
  EXPECT_LT(worst, 0.01) << "face_template.h is not the ICT face's landmarks (the table above is)";
  // The frame's sense: the subject's left eye on the image's right, the brows above the eyes, the
  // nose tip nearer the camera than the eyes.
  EXPECT_GT(kFaceTemplateMm[45].x, kFaceTemplateMm[36].x);
  EXPECT_LT(kFaceTemplateMm[19].y, kFaceTemplateMm[37].y);
  EXPECT_LT(kFaceTemplateMm[30].z, kFaceTemplateMm[36].z);
}

}  // namespace
}  // namespace avp::avatar

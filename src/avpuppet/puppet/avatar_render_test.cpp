// Image properties of real renders of the avatar.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "avpuppet/avatar/head.h"
#include "avpuppet/puppet/avatar_scene.h"
#include "avpuppet/render/renderer.h"

namespace avp::puppet {
namespace {

constexpr int kW = 360, kH = 288;

class AvatarRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    render::RendererOptions o;
    o.width = kW;
    o.height = kH;
    renderer_ = render::Renderer::Create(o).release();
  }
  static void TearDownTestSuite() { delete renderer_; }
  Image Render(const avatar::AvatarControls& c, View view = View::kFront) {
    return renderer_->Render(AvatarScene(head_.Pose(c), c.head, {view}, kW, kH));
  }
  static render::Renderer* renderer_;
  avatar::Head head_;
};
render::Renderer* AvatarRender::renderer_ = nullptr;

struct Region {
  int x0, y0, x1, y1;
};

// Pixels in a region whose colour satisfies `test` (BGR).
template <typename Test>
int Count(const Image& image, const Region& r, Test test) {
  int n = 0;
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) {
      const std::uint8_t* p = image.row(y) + 3 * x;
      n += test(p[2], p[1], p[0]);
    }
  return n;
}

// Where the avatar's own head-frame point lands in the front view.
Point2 Project(const avatar::AvatarControls& c, render::Vec3 p) {
  const avatar::HeadMeshes dummy;
  render::Scene s = AvatarScene(dummy, c.head, {View::kFront}, kW, kH);
  return render::ProjectToImage(s.camera, kW, kH, p);
}

Region Around(Point2 centre, int half_w, int half_h) {
  return {std::max(0, int(centre.x) - half_w), std::max(0, int(centre.y) - half_h),
          std::min(kW, int(centre.x) + half_w), std::min(kH, int(centre.y) + half_h)};
}

TEST_F(AvatarRender, OpeningTheJawShowsTheDarkMouth) {
  const Region mouth = Around(Project({}, {0, -34, 90}), 30, 24);
  const auto dark = [](int r, int g, int b) { return r + g + b < 200; };
  avatar::AvatarControls c;
  const int closed = Count(Render(c), mouth, dark);
  c.jaw_deg = 10;
  const int half = Count(Render(c), mouth, dark);
  c.jaw_deg = 22;
  const int wide = Count(Render(c), mouth, dark);
  EXPECT_LT(closed, 10);
  EXPECT_GT(half, closed + 40);
  EXPECT_GT(wide, half + 40);
}

TEST_F(AvatarRender, ClosingALidCoversTheEyeball) {
  // The avatar's left eye is on the viewer's right.
  const Region left_eye = Around(Project({}, {32, 30, 75}), 14, 10);
  const Region right_eye = Around(Project({}, {-32, 30, 75}), 14, 10);
  const auto white = [](int r, int g, int b) { return r > 190 && g > 190 && b > 190; };
  avatar::AvatarControls c;
  const Image open = Render(c);
  c.eyelid.left = 1.0;
  const Image closed = Render(c);
  EXPECT_GT(Count(open, left_eye, white), 20);
  EXPECT_EQ(Count(closed, left_eye, white), 0);
  EXPECT_GT(Count(closed, right_eye, white), 20);
}

TEST_F(AvatarRender, HeadMotionMovesTheFace) {
  const auto centroid = [](const Image& image) {
    double sx = 0, sy = 0, n = 0;
    const std::uint8_t* corner = image.row(0);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const std::uint8_t* p = image.row(y) + 3 * x;
        if (std::abs(p[0] - corner[0]) + std::abs(p[1] - corner[1]) + std::abs(p[2] - corner[2]) >
            30)
          sx += x, sy += y, ++n;
      }
    return Point2{sx / n, sy / n};
  };
  avatar::AvatarControls c;
  const Point2 rest = centroid(Render(c));
  c.head.tx = 30;  // camera x is image right
  const Point2 right = centroid(Render(c));
  c.head = {};
  c.head.ty = 30;  // camera y is image down
  const Point2 down = centroid(Render(c));
  EXPECT_GT(right.x, rest.x + 10);
  EXPECT_GT(down.y, rest.y + 10);
  // A roll (positive: clockwise on screen) moves the forehead to the right of the chin.
  c.head = {};
  c.head.rz = 0.3;
  const Image rolled = Render(c);
  const Region top = {0, 0, kW, kH / 3}, bottom = {0, 2 * kH / 3, kW, kH};
  const auto face_x = [&](const Image& img, const Region& r) {
    double sx = 0, n = 0;
    const std::uint8_t* corner = img.row(0);
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x) {
        const std::uint8_t* p = img.row(y) + 3 * x;
        if (std::abs(p[2] - corner[2]) > 30) sx += x, ++n;
      }
    return sx / std::max(n, 1.0);
  };
  EXPECT_GT(face_x(rolled, top), face_x(rolled, bottom) + 5);
}

TEST_F(AvatarRender, TheXrayViewShowsTheTongue) {
  avatar::AvatarControls c;
  c.jaw_deg = 12;
  // Pixels the tongue changes: the scene with it against the same scene without it.
  const auto tongue_pixels = [&](View view) {
    const avatar::HeadMeshes& meshes = head_.Pose(c);
    render::Scene scene = AvatarScene(meshes, c.head, {view}, kW, kH);
    const Image with = renderer_->Render(scene);
    std::erase_if(scene.items,
                  [&](const render::DrawItem& item) { return item.mesh == &meshes.tongue; });
    const Image without = renderer_->Render(scene);
    int changed = 0;
    for (std::size_t i = 0; i < with.stride() * with.height(); i += 3)
      changed += std::abs(with.data()[i + 2] - without.data()[i + 2]) > 8;
    return changed;
  };
  // Opaque skin hides the tongue (a closed-ish mouth seen from the side); the x-ray shows it.
  EXPECT_LT(tongue_pixels(View::kSide), 30);
  EXPECT_GT(tongue_pixels(View::kSideTranslucent), 120);  // measured 183 at 360x288
}

TEST_F(AvatarRender, TwoRunsGiveIdenticalPixels) {
  avatar::AvatarControls c;
  c.jaw_deg = 14;
  c.lip_rounding = 0.6;
  c.head.ry = 0.2;
  const Image a = Render(c);
  avatar::Head other;
  const Image b = renderer_->Render(AvatarScene(other.Pose(c), c.head, {}, kW, kH));
  ASSERT_EQ(a.stride() * a.height(), b.stride() * b.height());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.stride() * a.height()));
}

}  // namespace
}  // namespace avp::puppet

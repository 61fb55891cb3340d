#include "avpuppet/render/renderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "avpuppet/render/primitives.h"

// OSMesa keeps the framebuffer it makes for each OSMesaMakeCurrent buffer in a global list
// that OSMesaDestroyContext leaves alone (a few hundred bytes per context): Mesa's leak, not
// ours. LeakSanitizer reads this hook in the sanitizer build; elsewhere nothing calls it.
extern "C" const char* __lsan_default_suppressions() { return "leak:libOSMesa.so\n"; }

namespace avp::render {
namespace {

// Small images keep the suite fast; the renderer does not care about the size.
constexpr int kWidth = 160;
constexpr int kHeight = 128;

struct Bgr {
  int b = 0, g = 0, r = 0;
};

Bgr PixelAt(const Image& image, int x, int y) {
  const std::uint8_t* p = image.row(y) + 3 * x;
  return {p[0], p[1], p[2]};
}

int MaxDifference(Bgr a, Bgr b) {
  return std::max({std::abs(a.b - b.b), std::abs(a.g - b.g), std::abs(a.r - b.r)});
}

// The 8-bit output value of a flat linear colour.
Bgr Encoded(const Vec3& rgb) {
  const auto to8 = [](float c) {
    return static_cast<int>(std::lround(255.0f * SrgbFromLinear(c)));
  };
  return {to8(rgb[2]), to8(rgb[1]), to8(rgb[0])};
}

constexpr Vec3 kBackground = {0.05f, 0.1f, 0.2f};

RendererOptions SmallOptions() {
  RendererOptions options;
  options.width = kWidth;
  options.height = kHeight;
  return options;
}

// A camera 10 units in front of the origin; a unit sphere there is about 73 px across.
Scene BasicScene() {
  Scene scene;
  scene.camera.eye = {0, 0, 10};
  scene.camera.target = {0, 0, 0};
  scene.camera.near_plane = 1;
  scene.camera.far_plane = 50;
  scene.light.direction = {0, 0, 1};  // from the camera's side
  scene.light.ambient = 0.2f;
  scene.light.diffuse = 0.8f;
  scene.light.specular = 0.0f;
  scene.background = kBackground;
  return scene;
}

// Unlit: every pixel of an object is exactly its vertex colour, edges aside.
Scene FlatScene() {
  Scene scene = BasicScene();
  scene.light.ambient = 1.0f;
  scene.light.diffuse = 0.0f;
  return scene;
}

// One renderer for most tests: creating a context and compiling shaders is the slow part.
Renderer& Shared() {
  static const std::unique_ptr<Renderer> renderer = Renderer::Create(SmallOptions());
  return *renderer;
}

const Mesh& RedSphere() {
  static const Mesh mesh = MakeSphere(24, 32, {0.8f, 0.1f, 0.1f, 1.0f});
  return mesh;
}
const Mesh& GreenSphere() {
  static const Mesh mesh = MakeSphere(24, 32, {0.1f, 0.8f, 0.1f, 1.0f});
  return mesh;
}
const Mesh& BlueSphere() {
  static const Mesh mesh = MakeSphere(24, 32, {0.1f, 0.1f, 0.8f, 1.0f});
  return mesh;
}

// Pixels that differ from the background, and their centroid weighted by the difference.
struct Coverage {
  int pixels = 0;
  double x = 0, y = 0;
};

Coverage CoverageOf(const Image& image, Bgr background) {
  Coverage coverage;
  double weight = 0;
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const int d = MaxDifference(PixelAt(image, x, y), background);
      if (d == 0) continue;
      ++coverage.pixels;
      weight += d;
      coverage.x += d * x;
      coverage.y += d * y;
    }
  }
  if (weight > 0) {
    coverage.x /= weight;
    coverage.y /= weight;
  }
  return coverage;
}

bool SameImage(const Image& a, const Image& b) {
  return a.width() == b.width() && a.height() == b.height() && a.channels() == b.channels() &&
         std::equal(a.data(), a.data() + a.stride() * a.height(), b.data());
}

std::string ThrownMessage(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(Renderer, ReportsBackendAndRenderer) {
  Renderer& renderer = Shared();
  EXPECT_TRUE(renderer.backend() == "egl" || renderer.backend() == "osmesa");
  EXPECT_FALSE(renderer.gl_renderer().empty());
  EXPECT_FALSE(renderer.gl_version().empty());
  std::printf("auto backend: %s, GL_RENDERER %s, GL_VERSION %s\n", renderer.backend().c_str(),
              renderer.gl_renderer().c_str(), renderer.gl_version().c_str());
}

// CMakeLists.txt runs this suite a second time with EGL's vendor libraries hidden.
bool EglHidden() { return std::getenv("AVP_RENDER_TEST_WITHOUT_EGL") != nullptr; }

TEST(Renderer, AutoPrefersEglAndFallsBackToOsmesa) {
  RendererOptions egl_options = SmallOptions();
  egl_options.backend = "egl";
  if (EglHidden()) {
    EXPECT_EQ(Shared().backend(), "osmesa");
    const std::string message = ThrownMessage([&] { Renderer::Create(egl_options); });
    EXPECT_TRUE(Contains(message, "egl: ")) << message;
  } else {
    EXPECT_EQ(Shared().backend(), "egl") << "EGL is part of scripts/setup";
  }
}

TEST(Renderer, EmptySceneIsTheBackgroundColour) {
  const Image image = Shared().Render(BasicScene());
  ASSERT_EQ(image.width(), kWidth);
  ASSERT_EQ(image.height(), kHeight);
  ASSERT_EQ(image.channels(), 3);
  const Bgr expected = Encoded(kBackground);
  for (const auto& [x, y] : {std::pair{0, 0},
                             {kWidth - 1, 0},
                             {0, kHeight - 1},
                             {kWidth - 1, kHeight - 1},
                             {kWidth / 2, kHeight / 2}}) {
    EXPECT_LE(MaxDifference(PixelAt(image, x, y), expected), 1) << x << "," << y;
  }
}

TEST(Renderer, SphereCoversItsProjectedDisc) {
  Scene scene = BasicScene();
  scene.items = {{&RedSphere()}};
  const Image image = Shared().Render(scene);
  const Bgr background = Encoded(kBackground);
  // Radius in pixels: the projection of the sphere's top point (close enough at this distance).
  const Point2 center = ProjectToImage(scene.camera, kWidth, kHeight, {0, 0, 0});
  const Point2 top = ProjectToImage(scene.camera, kWidth, kHeight, {0, 1, 0});
  const double radius = center.y - top.y;
  ASSERT_GT(radius, 30.0);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const double r = std::hypot(x - center.x, y - center.y);
      const Bgr pixel = PixelAt(image, x, y);
      if (r < radius - 1.5) {
        ASSERT_GT(pixel.r, pixel.g + 40) << "inside at " << x << "," << y;
        ASSERT_GT(pixel.r, pixel.b + 40) << "inside at " << x << "," << y;
      } else if (r > radius + 1.5) {
        ASSERT_LE(MaxDifference(pixel, background), 1) << "outside at " << x << "," << y;
      }
    }
  }
  // The centre faces the light: ambient + diffuse = 1, the full vertex colour.
  EXPECT_LE(MaxDifference(PixelAt(image, kWidth / 2, kHeight / 2), Encoded({0.8f, 0.1f, 0.1f})), 3);
}

TEST(Renderer, ProjectToImageMatchesTheRenderedPosition) {
  Scene scene = FlatScene();  // uniform discs: their centroids are their centres
  const Vec3 where = {1.2f, 0.6f, -1.0f};
  scene.items = {{&GreenSphere(), ScaleTranslate(0.2f, where)}};
  const Coverage coverage = CoverageOf(Shared().Render(scene), Encoded(kBackground));
  const Point2 expected = ProjectToImage(scene.camera, kWidth, kHeight, where);
  ASSERT_GT(coverage.pixels, 20);
  EXPECT_NEAR(coverage.x, expected.x, 0.5);
  EXPECT_NEAR(coverage.y, expected.y, 0.5);
  // Right and up in the world are right and up in the image.
  EXPECT_GT(coverage.x, kWidth / 2.0);
  EXPECT_LT(coverage.y, kHeight / 2.0);
}

TEST(Renderer, LitSideFacesTheLight) {
  Scene scene = BasicScene();
  scene.light.direction = {1, 0, 0.3f};  // towards +x: the sphere's right-hand side
  scene.items = {{&RedSphere()}};
  const Image image = Shared().Render(scene);
  const int y = kHeight / 2;
  const int offset = 25;
  EXPECT_GT(PixelAt(image, kWidth / 2 + offset, y).r,
            PixelAt(image, kWidth / 2 - offset, y).r + 60);
}

TEST(Renderer, SpecularAddsAHighlight) {
  Scene scene = BasicScene();
  scene.items = {{&BlueSphere()}};
  const Bgr matte = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  scene.light.specular = 0.5f;
  const Bgr shiny = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  // White highlight: every channel rises, red and green (the dark ones) most.
  EXPECT_GT(shiny.r, matte.r + 50);
  EXPECT_GT(shiny.g, matte.g + 50);
  EXPECT_GE(shiny.b, matte.b);
}

TEST(Renderer, NearerObjectOccludesFartherOneInAnyOrder) {
  Scene scene = BasicScene();
  // On screen: the near sphere about 27 px in radius, the far one about 45 px.
  const DrawItem near{&GreenSphere(), ScaleTranslate(0.6f, {0, 0, 2})};
  const DrawItem far{&RedSphere(), ScaleTranslate(1.5f, {0, 0, -2})};
  for (const auto& items : {std::vector{near, far}, std::vector{far, near}}) {
    scene.items = items;
    const Image image = Shared().Render(scene);
    const Bgr center = PixelAt(image, kWidth / 2, kHeight / 2);
    EXPECT_GT(center.g, center.r + 100);
    // Outside the near sphere's disc, the far (larger) one shows.
    const Bgr rim = PixelAt(image, kWidth / 2 + 36, kHeight / 2);
    EXPECT_GT(rim.r, rim.g + 40);
  }
}

TEST(Renderer, TranslucentItemInFrontBlendsWithWhatIsBehind) {
  Scene scene = BasicScene();
  const DrawItem front{&BlueSphere(), ScaleTranslate(1.0f, {0, 0, 2})};
  const DrawItem back{&RedSphere(), ScaleTranslate(1.5f, {0, 0, -2})};
  scene.items = {front};
  const Bgr front_alone = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  scene.items = {back};
  const Bgr back_alone = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);

  const float alpha = 0.4f;
  DrawItem translucent_front = front;
  translucent_front.opacity = alpha;
  scene.items = {translucent_front, back};  // drawn after the opaque one whatever the order
  const Bgr blended = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  const auto mix = [alpha](int f, int b) {
    return static_cast<int>(std::lround(alpha * f + (1 - alpha) * b));
  };
  EXPECT_LE(
      MaxDifference(blended, {mix(front_alone.b, back_alone.b), mix(front_alone.g, back_alone.g),
                              mix(front_alone.r, back_alone.r)}),
      2);
  EXPECT_GT(blended.r, 60);  // the red one shows through
  EXPECT_GT(blended.b, 60);
}

TEST(Renderer, VertexAlphaMakesAnItemTranslucentLikeOpacity) {
  Scene scene = BasicScene();
  Mesh half_alpha = BlueSphere();
  for (Vertex& v : half_alpha.vertices) v.color[3] = 0.5f;
  const DrawItem back{&RedSphere(), ScaleTranslate(1.5f, {0, 0, -2})};
  scene.items = {{&half_alpha, ScaleTranslate(1.0f, {0, 0, 2})}, back};
  const Image by_vertex = Shared().Render(scene);
  scene.items = {{&BlueSphere(), ScaleTranslate(1.0f, {0, 0, 2}), 0.5f}, back};
  const Image by_opacity = Shared().Render(scene);
  EXPECT_TRUE(SameImage(by_vertex, by_opacity));
}

TEST(Renderer, MaterialBaseColourMultipliesTheVertexColour) {
  Scene scene = FlatScene();
  static const Mesh white = MakeSphere(24, 32, {1.0f, 1.0f, 1.0f, 1.0f});
  DrawItem item{&white, kIdentity};
  item.material.base_color = {0.5f, 0.2f, 0.1f, 1.0f};
  scene.items = {item};
  const Bgr centre = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  EXPECT_LE(MaxDifference(centre, Encoded({0.5f, 0.2f, 0.1f})), 2);
  // A base-colour alpha below 1 makes the item translucent, like opacity.
  item.material.base_color = {1.0f, 1.0f, 1.0f, 0.5f};
  scene.items = {item};
  const Image by_material = Shared().Render(scene);
  item.material.base_color = {1.0f, 1.0f, 1.0f, 1.0f};
  item.opacity = 0.5f;
  scene.items = {item};
  EXPECT_TRUE(SameImage(by_material, Shared().Render(scene)));
}

TEST(Renderer, MaterialSpecularOverridesTheLights) {
  Scene scene = BasicScene();
  DrawItem item{&RedSphere(), kIdentity};
  scene.items = {item};
  const Bgr matte = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  item.material = MaterialFromPbr({1, 1, 1, 1}, 0.2f, 0.0f);
  EXPECT_GT(item.material.shininess, 50.0f);
  EXPECT_GT(item.material.specular, 0.0f);
  scene.items = {item};
  const Bgr shiny = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  EXPECT_GT(shiny.g, matte.g + 10);  // a white highlight on red
  const Material rough = MaterialFromPbr({1, 1, 1, 1}, 0.9f, 0.0f);
  EXPECT_LT(rough.shininess, item.material.shininess);
  EXPECT_LT(rough.specular, item.material.specular);
}

TEST(Renderer, OverlaysBlendInItemOrderWithoutWritingDepth) {
  Scene scene = FlatScene();
  const DrawItem back{&RedSphere(), ScaleTranslate(1.5f, {0, 0, -2})};
  // Culled: an overlay blends every surface it has, the sphere's back half too.
  DrawItem green{&GreenSphere(), ScaleTranslate(1.0f, {0, 0, 0}), 0.5f, true};
  green.blend = BlendMode::kOverlay;
  DrawItem blue{&BlueSphere(), ScaleTranslate(1.0f, {0, 0, 1}), 0.5f, true};
  blue.blend = BlendMode::kOverlay;
  // The nearer blue overlay first, then the farther green one: with no depth written by the
  // blue one, the green one still blends over it (a translucent item would be hidden).
  scene.items = {blue, green, back};
  const Bgr p = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  const Vec3 red{0.8f, 0.1f, 0.1f};
  const auto over = [](const Bgr& under, const Bgr& top) {
    return Bgr{(under.b + top.b) / 2, (under.g + top.g) / 2, (under.r + top.r) / 2};
  };
  const Bgr expected =
      over(over(Encoded(red), Encoded({0.1f, 0.1f, 0.8f})), Encoded({0.1f, 0.8f, 0.1f}));
  EXPECT_LE(MaxDifference(p, expected), 3);
  // Behind an opaque item an overlay is hidden.
  DrawItem hidden = green;
  hidden.model = ScaleTranslate(1.0f, {0, 0, -4});
  scene.items = {hidden, back};
  EXPECT_LE(MaxDifference(PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2), Encoded(red)),
            2);
}

TEST(Renderer, ScissorLimitsAnItemToItsRectangleAndNotTheClear) {
  Scene scene = FlatScene();
  // A sphere 8 units across fills the picture; the scissor keeps a 20 x 10 rectangle of it.
  DrawItem item{&RedSphere(), ScaleTranslate(4.0f, {0, 0, 0})};
  item.scissor = PixelRect{70, 50, 20, 10};
  scene.items = {item};
  const Image limited = Shared().Render(scene);
  const Bgr background = Encoded(kBackground);
  const Bgr red = Encoded({0.8f, 0.1f, 0.1f});
  // Inside, the sphere; more than a pixel outside, the background. On the rectangle's edge
  // llvmpipe's multisampled scissor lets some samples of the pixel row above and column left of
  // it through (see DrawItem::scissor).
  int red_inside = 0, drawn_outside = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x) {
      if (x >= 70 && x < 90 && y >= 50 && y < 60) {
        red_inside += MaxDifference(PixelAt(limited, x, y), red) <= 1;
      } else if (x < 69 || x > 90 || y < 49 || y > 60) {
        drawn_outside += MaxDifference(PixelAt(limited, x, y), background) > 0;
      }
    }
  EXPECT_GE(red_inside, 18 * 8);  // rows 50..59 from the top, as ProjectToImage counts them
  EXPECT_EQ(drawn_outside, 0);
  // A rectangle reaching out of the image is clipped to it; an empty one draws nothing.
  scene.items[0].scissor = PixelRect{-10, -10, 15, 12};
  const Coverage corner = CoverageOf(Shared().Render(scene), background);
  EXPECT_GE(corner.pixels, 5 * 2);
  EXPECT_LE(corner.pixels, 6 * 3);
  EXPECT_LT(corner.x, 3.0);
  EXPECT_LT(corner.y, 2.0);
  scene.items[0].scissor = PixelRect{40, 40, 0, 10};
  EXPECT_EQ(CoverageOf(Shared().Render(scene), background).pixels, 0);
  // The next frame's clear and the other items are not limited by it.
  DrawItem whole = item;
  whole.scissor.reset();
  scene.items = {item, whole};
  const Image both = Shared().Render(scene);
  scene.items = {whole};
  EXPECT_TRUE(SameImage(both, Shared().Render(scene)));
}

TEST(Renderer, ClipPlaneCutsAnItemAndOnlyThatItem) {
  Scene scene = FlatScene();
  // Keep x >= 0 of a sphere (the image's right half); a second sphere below is whole.
  DrawItem cut{&RedSphere(), ScaleTranslate(1.0f, {0, 0.6f, 0})};
  cut.clip_plane = std::array<float, 4>{1, 0, 0, 0};
  const DrawItem whole{&GreenSphere(), ScaleTranslate(1.0f, {0, -0.6f, 0})};
  scene.items = {cut, whole};
  const Image image = Shared().Render(scene);
  const Bgr background = Encoded(kBackground);
  const Point2 top = ProjectToImage(scene.camera, kWidth, kHeight, {0, 0.6f, 0});
  const Point2 bottom = ProjectToImage(scene.camera, kWidth, kHeight, {0, -0.6f, 0});
  const int y_top = static_cast<int>(top.y) - 5, y_bottom = static_cast<int>(bottom.y) + 5;
  EXPECT_EQ(MaxDifference(PixelAt(image, kWidth / 2 - 10, y_top), background), 0);
  EXPECT_GT(MaxDifference(PixelAt(image, kWidth / 2 + 10, y_top), background), 50);
  EXPECT_GT(MaxDifference(PixelAt(image, kWidth / 2 - 10, y_bottom), background), 50);
  EXPECT_GT(MaxDifference(PixelAt(image, kWidth / 2 + 10, y_bottom), background), 50);
  // Drawn before the cut item or after it, the other item is whole.
  scene.items = {whole, cut};
  EXPECT_TRUE(SameImage(image, Shared().Render(scene)));
}

TEST(Renderer, AlphaMaskDiscardsBelowTheCutoffAndDrawsTheRestOpaque) {
  Scene scene = FlatScene();
  Mesh mesh = MakeSphere(24, 32, {0.1f, 0.8f, 0.1f, 1.0f});
  for (Vertex& v : mesh.vertices) v.color[3] = v.position[1] > 0.0f ? 0.9f : 0.1f;
  const DrawItem back{&RedSphere(), ScaleTranslate(1.5f, {0, 0, -2})};
  DrawItem masked{&mesh, ScaleTranslate(1.0f, {0, 0, 1})};
  masked.alpha_cutoff = 0.5f;
  scene.items = {masked, back};
  const Image image = Shared().Render(scene);
  // Upper half (image rows above the centre): opaque green; lower half: the red sphere.
  EXPECT_LE(
      MaxDifference(PixelAt(image, kWidth / 2, kHeight / 2 - 20), Encoded({0.1f, 0.8f, 0.1f})), 2);
  EXPECT_LE(
      MaxDifference(PixelAt(image, kWidth / 2, kHeight / 2 + 20), Encoded({0.8f, 0.1f, 0.1f})), 2);
}

TEST(Renderer, TranslucentItemShowsOnlyItsNearestSurface) {
  // A translucent sphere over the background: its back half must not add a second layer.
  Scene scene = BasicScene();
  scene.items = {{&BlueSphere()}};
  const Bgr opaque = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  scene.items = {{&BlueSphere(), kIdentity, 0.5f}};
  const Bgr blended = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  const Bgr background = Encoded(kBackground);
  EXPECT_NEAR(blended.b, 0.5 * (opaque.b + background.b), 2);
  EXPECT_NEAR(blended.g, 0.5 * (opaque.g + background.g), 2);
  EXPECT_NEAR(blended.r, 0.5 * (opaque.r + background.r), 2);
}

TEST(Renderer, OpaqueItemShowsThroughTranslucentShell) {
  // The tongue-through-skin case: an opaque object inside a translucent closed surface.
  Scene scene = BasicScene();
  const DrawItem inner{&RedSphere(), ScaleTranslate(0.5f, {0, 0, 0})};
  scene.items = {inner};
  const Bgr inner_alone = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  scene.items = {{&BlueSphere()}};
  const Bgr shell_alone = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  scene.items = {{&BlueSphere(), kIdentity, 0.5f}, inner};
  const Image image = Shared().Render(scene);
  const Bgr center = PixelAt(image, kWidth / 2, kHeight / 2);
  EXPECT_NEAR(center.r, 0.5 * (shell_alone.r + inner_alone.r), 2);
  EXPECT_NEAR(center.b, 0.5 * (shell_alone.b + inner_alone.b), 2);
  // Beside the inner sphere only the shell and the background mix.
  const Bgr side = PixelAt(image, kWidth / 2 + 28, kHeight / 2);
  EXPECT_LT(side.r, center.r);
}

TEST(Renderer, TranslucentItemsAreSortedBackToFront) {
  Scene scene = BasicScene();
  const DrawItem near{&GreenSphere(), ScaleTranslate(1.0f, {0.3f, 0, 2}), 0.5f};
  const DrawItem far{&RedSphere(), ScaleTranslate(1.0f, {-0.3f, 0, -1}), 0.5f};
  scene.items = {near, far};
  const Image near_first = Shared().Render(scene);
  scene.items = {far, near};
  const Image far_first = Shared().Render(scene);
  EXPECT_TRUE(SameImage(near_first, far_first));
  // Where they overlap, the near (green) one is blended last and dominates.
  const Bgr center = PixelAt(near_first, kWidth / 2, kHeight / 2);
  EXPECT_GT(center.g, center.r);
}

TEST(Renderer, MovingTheCameraMovesTheObjectTheOtherWay) {
  // Unlit, so that the centroid of the pixels is the centre of the disc. An off-axis sphere
  // projects to an ellipse whose centre lies slightly outside its centre's projection (0.4 px
  // here).
  Scene scene = FlatScene();
  scene.items = {{&RedSphere()}};
  const Bgr background = Encoded(kBackground);
  const Coverage centred = CoverageOf(Shared().Render(scene), background);
  EXPECT_NEAR(centred.x, (kWidth - 1) / 2.0, 0.5);
  EXPECT_NEAR(centred.y, (kHeight - 1) / 2.0, 0.5);

  Scene right = scene;  // camera moved right: the sphere moves left in the image
  right.camera.eye = {1, 0, 10};
  right.camera.target = {1, 0, 0};
  const Coverage moved_left = CoverageOf(Shared().Render(right), background);
  EXPECT_NEAR(moved_left.x, ProjectToImage(right.camera, kWidth, kHeight, {0, 0, 0}).x, 0.5);
  EXPECT_LT(moved_left.x, centred.x - 30);

  Scene up = scene;  // camera moved up: the sphere moves down
  up.camera.eye = {0, 1, 10};
  up.camera.target = {0, 1, 0};
  const Coverage moved_down = CoverageOf(Shared().Render(up), background);
  EXPECT_GT(moved_down.y, centred.y + 30);

  Scene closer = scene;  // nearer: bigger
  closer.camera.eye = {0, 0, 7};
  EXPECT_GT(CoverageOf(Shared().Render(closer), background).pixels, 1.8 * centred.pixels);
}

TEST(Renderer, RenderingIsDeterministic) {
  Scene scene = BasicScene();
  scene.light.specular = 0.3f;
  scene.items = {{&RedSphere()}, {&GreenSphere(), ScaleTranslate(0.5f, {0.8f, 0.3f, 1}), 0.6f}};
  const Image first = Shared().Render(scene);
  const Image second = Shared().Render(scene);
  EXPECT_TRUE(SameImage(first, second));
}

TEST(Renderer, MsaaGivesIntermediateEdgePixels) {
  RendererOptions options = SmallOptions();
  options.msaa = 0;
  const auto aliased_renderer = Renderer::Create(options);
  Scene scene = FlatScene();
  scene.items = {{&RedSphere()}};
  const Bgr background = Encoded(kBackground);
  const Bgr object = Encoded({0.8f, 0.1f, 0.1f});
  const auto count_intermediate = [&](const Image& image) {
    int count = 0;
    for (int y = 0; y < image.height(); ++y) {
      for (int x = 0; x < image.width(); ++x) {
        const Bgr p = PixelAt(image, x, y);
        if (MaxDifference(p, background) > 1 && MaxDifference(p, object) > 1) ++count;
      }
    }
    return count;
  };
  EXPECT_EQ(count_intermediate(aliased_renderer->Render(scene)), 0);
  ASSERT_EQ(Shared().options().msaa, 4);
  // The silhouette is about 230 px long; most of its pixels are partly covered.
  EXPECT_GT(count_intermediate(Shared().Render(scene)), 100);
}

TEST(Renderer, BackFacesAreLitWithTheFlippedNormalOrCulled) {
  // A square in the z = 0 plane, its normal towards the camera, counter-clockwise as seen from
  // the camera; the same square wound the other way shows its back face, with the normal away.
  const Vertex corner = {{0, 0, 0}, {0, 0, 1}, {0.6f, 0.6f, 0.6f, 1.0f}};
  Mesh front;
  for (const auto& [x, y] : {std::pair{-1.0f, -1.0f}, {1.0f, -1.0f}, {1.0f, 1.0f}, {-1.0f, 1.0f}}) {
    Vertex v = corner;
    v.position[0] = x;
    v.position[1] = y;
    front.vertices.push_back(v);
  }
  front.indices = {0, 1, 2, 0, 2, 3};
  Mesh back = front;
  back.indices = {0, 2, 1, 0, 3, 2};
  for (Vertex& v : back.vertices) v.normal[2] = -1;

  Scene scene = BasicScene();
  scene.items = {{&front}};
  const Bgr front_lit = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  scene.items = {{&back}};
  const Bgr back_lit = PixelAt(Shared().Render(scene), kWidth / 2, kHeight / 2);
  EXPECT_LE(MaxDifference(front_lit, back_lit), 1);
  EXPECT_LE(MaxDifference(front_lit, Encoded({0.6f, 0.6f, 0.6f})), 2);

  DrawItem culled{&back};
  culled.cull_back_faces = true;
  scene.items = {culled};
  EXPECT_EQ(CoverageOf(Shared().Render(scene), Encoded(kBackground)).pixels, 0);
  culled.mesh = &front;
  scene.items = {culled};
  EXPECT_GT(CoverageOf(Shared().Render(scene), Encoded(kBackground)).pixels, 1000);
}

TEST(Renderer, FollowsMeshChangesBetweenRenders) {
  Mesh mesh = MakeSphere(16, 24, {0.7f, 0.7f, 0.2f, 1.0f});
  Scene scene = BasicScene();
  scene.items = {{&mesh}};
  const Bgr background = Encoded(kBackground);
  const Coverage before = CoverageOf(Shared().Render(scene), background);

  // New vertex positions, same buffers: the head deforming from frame to frame.
  for (Vertex& v : mesh.vertices) v.position[0] += 1.0f;
  const Coverage moved = CoverageOf(Shared().Render(scene), background);
  EXPECT_GT(moved.x, before.x + 30);

  // Indices changed in place (same size, same address): half the triangles collapse.
  for (std::size_t i = mesh.indices.size() / 2; i < mesh.indices.size(); ++i) mesh.indices[i] = 0;
  const Coverage halved = CoverageOf(Shared().Render(scene), background);
  EXPECT_LT(halved.pixels, 0.7 * moved.pixels);

  // The mesh grows: a second sphere appended, so both buffers must be reallocated.
  const Mesh other = MakeSphere(16, 24, {0.2f, 0.7f, 0.7f, 1.0f});
  const auto offset = static_cast<std::uint32_t>(mesh.vertices.size());
  for (Vertex v : other.vertices) {
    v.position[0] -= 1.5f;
    mesh.vertices.push_back(v);
  }
  for (const std::uint32_t i : other.indices) mesh.indices.push_back(offset + i);
  const Coverage grown = CoverageOf(Shared().Render(scene), background);
  EXPECT_GT(grown.pixels, halved.pixels + 2000);
}

TEST(Renderer, OneMeshCanBeDrawnSeveralTimes) {
  Scene scene = BasicScene();
  scene.items = {{&RedSphere(), ScaleTranslate(0.5f, {-1, 0, 0})},
                 {&RedSphere(), ScaleTranslate(0.5f, {1, 0, 0})}};
  const Image image = Shared().Render(scene);
  const Point2 left = ProjectToImage(scene.camera, kWidth, kHeight, {-1, 0, 0});
  const Point2 right = ProjectToImage(scene.camera, kWidth, kHeight, {1, 0, 0});
  const Bgr background = Encoded(kBackground);
  EXPECT_GT(MaxDifference(PixelAt(image, std::lround(left.x), std::lround(left.y)), background),
            50);
  EXPECT_GT(MaxDifference(PixelAt(image, std::lround(right.x), std::lround(right.y)), background),
            50);
  EXPECT_LE(MaxDifference(PixelAt(image, kWidth / 2, kHeight / 2), background), 1);
}

TEST(Renderer, RejectsBadScenesAndStaysUsable) {
  Renderer& renderer = Shared();
  Scene scene = BasicScene();
  scene.items = {{nullptr}};
  EXPECT_TRUE(Contains(ThrownMessage([&] { renderer.Render(scene); }), "no mesh"));

  Mesh bad = MakeSphere(4, 4, {1, 1, 1, 1});
  bad.indices.back() = static_cast<std::uint32_t>(bad.vertices.size());
  scene.items = {{&bad}};
  EXPECT_TRUE(Contains(ThrownMessage([&] { renderer.Render(scene); }), "out of range"));
  bad.indices.pop_back();
  EXPECT_TRUE(Contains(ThrownMessage([&] { renderer.Render(scene); }), "multiple of 3"));

  scene = BasicScene();
  scene.camera.target = scene.camera.eye;
  EXPECT_TRUE(Contains(ThrownMessage([&] { renderer.Render(scene); }), "coincide"));
  scene = BasicScene();
  scene.camera.up = {0, 0, 1};
  EXPECT_TRUE(Contains(ThrownMessage([&] { renderer.Render(scene); }), "parallel"));
  scene = BasicScene();
  scene.camera.near_plane = 0;
  EXPECT_TRUE(Contains(ThrownMessage([&] { renderer.Render(scene); }), "near"));
  scene = BasicScene();
  scene.items = {{&RedSphere(), ScaleTranslate(0.0f, {0, 0, 0})}};
  EXPECT_TRUE(Contains(ThrownMessage([&] { renderer.Render(scene); }), "singular"));

  scene = BasicScene();
  scene.items = {{&RedSphere()}};
  const Image image = renderer.Render(scene);
  EXPECT_GT(CoverageOf(image, Encoded(kBackground)).pixels, 1000);
}

TEST(RendererOptions, BadOptionsThrowClearMessages) {
  RendererOptions options = SmallOptions();
  options.width = 0;
  EXPECT_TRUE(Contains(ThrownMessage([&] { Renderer::Create(options); }), "image size"));
  options = SmallOptions();
  options.height = -5;
  EXPECT_TRUE(Contains(ThrownMessage([&] { Renderer::Create(options); }), "0x-5"));
  options = SmallOptions();
  options.backend = "vulkan";
  const std::string message = ThrownMessage([&] { Renderer::Create(options); });
  EXPECT_TRUE(Contains(message, "unknown renderer backend 'vulkan'")) << message;
  options = SmallOptions();
  options.msaa = 3;
  EXPECT_TRUE(Contains(ThrownMessage([&] { Renderer::Create(options); }), "msaa"));
  EXPECT_EQ(SmallOptions().Check(), "");
}

// Creates a renderer with the given backend, or explains why there is none.
std::unique_ptr<Renderer> TryCreate(const std::string& backend, std::string* why) {
  RendererOptions options = SmallOptions();
  options.backend = backend;
  try {
    return Renderer::Create(options);
  } catch (const std::runtime_error& e) {
    *why = e.what();
    return nullptr;
  }
}

class Backend : public testing::TestWithParam<const char*> {};

TEST_P(Backend, RendersLikeTheDefault) {
  std::string why;
  const auto renderer = TryCreate(GetParam(), &why);
  if (!renderer) GTEST_SKIP() << "backend " << GetParam() << " unavailable here: " << why;
  EXPECT_EQ(renderer->backend(), GetParam());
  Scene scene = BasicScene();
  scene.items = {{&RedSphere()}, {&GreenSphere(), ScaleTranslate(0.5f, {0.8f, 0.3f, 1}), 0.6f}};
  const Image image = renderer->Render(scene);
  const Image reference = Shared().Render(scene);
  ASSERT_EQ(image.width(), reference.width());
  double total = 0;
  for (std::size_t i = 0; i < image.stride() * image.height(); ++i) {
    total += std::abs(image.data()[i] - reference.data()[i]);
  }
  EXPECT_LT(total / static_cast<double>(image.stride() * image.height()), 0.5);
}

INSTANTIATE_TEST_SUITE_P(Renderer, Backend, testing::Values("egl", "osmesa"));

TEST(Renderer, RenderersOfBothBackendsInterleave) {
  std::string why;
  const auto egl = TryCreate("egl", &why);
  if (!egl) GTEST_SKIP() << "no EGL: " << why;
  const auto osmesa = TryCreate("osmesa", &why);
  if (!osmesa) GTEST_SKIP() << "no OSMesa: " << why;
  Scene red = BasicScene();
  red.items = {{&RedSphere()}};
  Scene green = BasicScene();
  green.items = {{&GreenSphere(), ScaleTranslate(0.7f, {0.5f, 0, 0})}};
  const Image egl_red = egl->Render(red);
  const Image osmesa_green = osmesa->Render(green);
  // Each must keep drawing into its own context whichever drew last on this thread.
  for (int i = 0; i < 2; ++i) {
    EXPECT_TRUE(SameImage(egl->Render(red), egl_red));
    EXPECT_TRUE(SameImage(osmesa->Render(green), osmesa_green));
  }
}

TEST(Renderer, CanBeHandedToAnotherThread) {
  Scene scene = BasicScene();
  scene.items = {{&RedSphere()}};
  const Image here = Shared().Render(scene);
  Image there;
  std::string error;
  std::thread worker([&] {
    try {
      there = Shared().Render(scene);
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  worker.join();
  EXPECT_EQ(error, "");
  EXPECT_TRUE(SameImage(here, there));
  EXPECT_TRUE(SameImage(here, Shared().Render(scene)));
}

TEST(Srgb, TransferFunctionsInvertEachOther) {
  for (float c = 0.0f; c <= 1.0f; c += 0.05f) {
    EXPECT_NEAR(LinearFromSrgb(SrgbFromLinear(c)), c, 1e-5f);
  }
  EXPECT_NEAR(SrgbFromLinear(0.5f), 0.7354f, 1e-3f);
  EXPECT_EQ(SrgbFromLinear(2.0f), 1.0f);
}

TEST(Primitives, SphereHasTheAdvertisedTriangleCount) {
  const Mesh sphere = MakeSphere(76, 100, {1, 1, 1, 1});
  EXPECT_EQ(sphere.indices.size(), 3u * 2 * 100 * 75);
  for (const Vertex& v : sphere.vertices) {
    EXPECT_NEAR(std::hypot(v.position[0], v.position[1], v.position[2]), 1.0f, 1e-5f);
  }
  EXPECT_THROW(MakeSphere(1, 8, {1, 1, 1, 1}), std::invalid_argument);
}

}  // namespace
}  // namespace avp::render

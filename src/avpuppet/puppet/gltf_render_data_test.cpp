// The ICT head (../shared/data/avatars/ict-face) driven by face states and rendered as the
// puppet renders it: the expressions, blink, gaze and head turn show in the pictures, and our own
// tracker finds the rendered face. Set AVP_RENDER_DIR to keep the PNGs.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/gltf/mesh_topology.h"
#include "avpuppet/puppet/gltf_scene.h"
#include "avpuppet/render/renderer.h"
#include "avpuppet/tracking/track_video.h"
#include "avpuppet/video/image_io.h"

namespace avp::puppet {
namespace {

namespace fs = std::filesystem;
constexpr int kWidth = 720;
constexpr int kHeight = 576;
constexpr double kPi = 3.14159265358979323846;

fs::path IctGlb() {
  const auto data = avp::FindDataDir();
  const fs::path glb = data ? *data / "avatars" / "ict-face" / "ict-face.glb" : fs::path();
  return fs::exists(glb) ? glb : fs::path();
}

#define AVP_REQUIRE_ICT()                                                                   \
  if (IctGlb().empty()) {                                                                   \
    if (std::getenv("AVP_REQUIRE_DATA") != nullptr) FAIL() << "ict-face.glb not found";     \
    GTEST_SKIP() << "ict-face.glb not found (set AVP_DATA_DIR or place the shared data at " \
                    "../shared/data beside the source tree)";                               \
  }

// The rig's tests read the skin material's own colour (the lips' hue, the lids' skin): the face
// unpainted (avatar/face_paint.h). IctRender.LipsAndBrowsArePaintedWhereItsLandmarksAre draws
// the painted face, the default.
avatar::GltfAvatar& Ict(bool painted = false) {
  static const std::unique_ptr<avatar::GltfAvatar> plain = [] {
    avatar::GltfAvatarOptions o;
    o.paint_face = false;
    return avatar::GltfAvatar::Load(IctGlb(), o);
  }();
  static const std::unique_ptr<avatar::GltfAvatar> default_face =
      avatar::GltfAvatar::Load(IctGlb());
  return painted ? *default_face : *plain;
}

render::Renderer& Renderer() {
  static const std::unique_ptr<render::Renderer> renderer = [] {
    render::KeepFreedMemoryInTheHeap();
    render::RendererOptions o;
    o.width = kWidth;
    o.height = kHeight;
    return render::Renderer::Create(o);
  }();
  return *renderer;
}

FaceState With(std::initializer_list<std::pair<Blendshape, double>> weights) {
  FaceState s;
  for (const auto& [b, w] : weights) s.blendshapes[static_cast<std::size_t>(b)] = w;
  return s;
}

struct Rendered {
  Image image;
  render::Scene scene;
  std::array<gltf::Vec3, 68> landmarks;  // as posed for this render, asset frame
  Point2 Project(const gltf::Vec3& p_in_asset) const {
    const render::Mat4& m = scene.items.front().model;
    const render::Vec3 w = {
        m[0] * p_in_asset.x + m[4] * p_in_asset.y + m[8] * p_in_asset.z + m[12],
        m[1] * p_in_asset.x + m[5] * p_in_asset.y + m[9] * p_in_asset.z + m[13],
        m[2] * p_in_asset.x + m[6] * p_in_asset.y + m[10] * p_in_asset.z + m[14]};
    return render::ProjectToImage(scene.camera, kWidth, kHeight, w);
  }
  Point2 Landmark(int id) const { return Project(landmarks[static_cast<std::size_t>(id)]); }
};

Rendered Render(const FaceState& state, const std::string& name, View view = View::kFront,
                bool painted = false) {
  avatar::GltfAvatar& ict = Ict(painted);
  ict.Pose(state, view != View::kSideTranslucent);  // as the rig poses it
  SceneOptions options;
  options.view = view;
  Rendered r;
  r.scene = GltfAvatarScene(ict, state.head, options, kWidth, kHeight);
  r.image = Renderer().Render(r.scene);
  for (int id = 0; id < 68; ++id) r.landmarks[static_cast<std::size_t>(id)] = *ict.Landmark(id);
  if (const char* dir = std::getenv("AVP_RENDER_DIR")) {
    video::SaveImage(fs::path(dir) / ("ict-" + name + ".png"), r.image);
  }
  return r;
}

// Pixels of a box around `centre` (half sizes in pixels) for which `test(b, g, r)` holds.
template <typename Test>
int CountPixels(const Image& image, Point2 centre, int half_w, int half_h, Test test) {
  int n = 0;
  for (int y = static_cast<int>(centre.y) - half_h; y <= static_cast<int>(centre.y) + half_h; ++y) {
    for (int x = static_cast<int>(centre.x) - half_w; x <= static_cast<int>(centre.x) + half_w;
         ++x) {
      if (x < 0 || y < 0 || x >= image.width() || y >= image.height()) continue;
      const std::uint8_t* p = image.row(y) + 3 * x;
      if (test(p[0], p[1], p[2])) ++n;
    }
  }
  return n;
}

// Inside the mouth (its lining, seen through open lips) or the iris: dark; skin is light.
bool Dark(int b, int g, int r) { return r < 110 && g < 80 && b < 80; }

// The lips are the skin material, lit or shaded: green about 0.77 of red. The mouth's lining
// (0.25), the tongue (0.55) and the teeth (0.97) are not; nor is anything nearly black.
bool NotSkinHue(int b, int g, int r) {
  (void)b;
  const double ratio = static_cast<double>(g) / std::max(r, 1);
  return r < 60 || ratio < 0.68 || ratio > 0.88;
}

// Mean BGR of a small box.
std::array<double, 3> MeanColour(const Image& image, Point2 centre, int half) {
  std::array<double, 3> sum{};
  int n = 0;
  for (int y = static_cast<int>(centre.y) - half; y <= static_cast<int>(centre.y) + half; ++y)
    for (int x = static_cast<int>(centre.x) - half; x <= static_cast<int>(centre.x) + half; ++x) {
      const std::uint8_t* p = image.row(y) + 3 * x;
      for (int c = 0; c < 3; ++c) sum[static_cast<std::size_t>(c)] += p[c];
      ++n;
    }
  for (double& v : sum) v /= n;
  return sum;
}

// Within `tolerance` of `skin` in every channel.
auto LikeSkin(const std::array<double, 3>& skin, double tolerance) {
  return [skin, tolerance](int b, int g, int r) {
    return std::abs(b - skin[0]) < tolerance && std::abs(g - skin[1]) < tolerance &&
           std::abs(r - skin[2]) < tolerance;
  };
}

Point2 Mid(Point2 a, Point2 b) { return {(a.x + b.x) / 2, (a.y + b.y) / 2}; }

TEST(IctRender, AllArkitBlendshapesButTongueOutHaveTargets) {
  AVP_REQUIRE_ICT();
  EXPECT_EQ(Ict().missing_warning(),
            "ict-face.glb: no targets for 1 of 52 ARKit blendshapes: tongueOut");
  // browInnerUp drives both of ICT's split targets.
  Ict().Pose(With({{Blendshape::kBrowInnerUp, 1.0}}));
  EXPECT_EQ(Ict().weights()[static_cast<std::size_t>(Ict().asset().FindTarget("browInnerUp_L"))],
            1.0f);
  EXPECT_EQ(Ict().weights()[static_cast<std::size_t>(Ict().asset().FindTarget("browInnerUp_R"))],
            1.0f);
}

TEST(IctRender, LipsOpenWithTheJawAndMeetWithMouthClose) {
  AVP_REQUIRE_ICT();
  const Rendered neutral = Render({}, "neutral");
  const Rendered open = Render(With({{Blendshape::kJawOpen, 1.0}}), "jawOpen");
  const Rendered closed =
      Render(With({{Blendshape::kJawOpen, 0.3}, {Blendshape::kMouthClose, 0.3}}),
             "jawOpen0.3_mouthClose0.3");
  // Pixels between the inner lip middles unlike the lips (the skin material): the mouth's
  // lining, the tongue or the teeth.
  const auto dark_in_mouth = [](const Rendered& r) {
    const Point2 centre = Mid(r.Landmark(62), r.Landmark(66));
    const int half_w = static_cast<int>(0.35 * std::abs(r.Landmark(64).x - r.Landmark(60).x));
    return CountPixels(r.image, centre, half_w, 3, NotSkinHue);
  };
  const int n_open = dark_in_mouth(open);
  const int n_closed = dark_in_mouth(closed);
  const int n_neutral = dark_in_mouth(neutral);
  std::printf(
      "pixels of the mouth inside between the lips: neutral %d, jawOpen 1: %d, jawOpen = "
      "mouthClose = 0.3: %d\n",
      n_neutral, n_open, n_closed);
  EXPECT_GT(n_open, 100);
  EXPECT_LE(n_closed, 2);
  // The jaw drops the chin.
  EXPECT_GT(open.Landmark(8).y - neutral.Landmark(8).y, 20.0);
}

// As light reaches a real mouth (avatar/mouth_shade.h): between parted lips the mouth is dark,
// the front teeth in it lit, not the bright tongue a rasteriser without shadows shows; the x-ray
// view (posed unshaded) still shows the tongue lit.
TEST(IctRender, TheOpenMouthIsDarkInsideWithTheFrontTeethLit) {
  AVP_REQUIRE_ICT();
  const FaceState state = With({{Blendshape::kJawOpen, 0.35}});
  const Rendered shaded = Render(state, "jawOpen0.35-shaded");
  Ict().Pose(state, false);
  const Image lit = Renderer().Render(GltfAvatarScene(Ict(), state.head, {}, kWidth, kHeight));
  // The gap's middle third, between the inner lips' middles (landmarks 62, 66).
  const Point2 top = shaded.Landmark(62), bottom = shaded.Landmark(66);
  const Point2 centre = Mid(top, bottom);
  const int half_w =
      static_cast<int>(0.3 * std::abs(shaded.Landmark(64).x - shaded.Landmark(60).x));
  const int half_h = static_cast<int>(0.3 * std::abs(bottom.y - top.y));
  ASSERT_GE(half_h, 3);
  const auto very_dark = [](int b, int g, int r) { return r < 60 && g < 45 && b < 45; };
  const auto bright = [](int b, int g, int r) { return r > 170 && g > 160 && b > 150; };
  const int area = (2 * half_w + 1) * (2 * half_h + 1);
  const int dark_shaded = CountPixels(shaded.image, centre, half_w, half_h, very_dark);
  const int dark_lit = CountPixels(lit, centre, half_w, half_h, very_dark);
  // The upper front teeth, just under the upper lip's inner edge, as lit as without the shade.
  const Point2 teeth = {top.x, top.y + 2};
  const int teeth_shaded = CountPixels(shaded.image, teeth, half_w, 2, bright);
  const int teeth_lit = CountPixels(lit, teeth, half_w, 2, bright);
  std::printf(
      "mouth's gap (%d px): very dark %d shaded, %d lit; bright teeth under the lip %d shaded, "
      "%d lit\n",
      area, dark_shaded, dark_lit, teeth_shaded, teeth_lit);
  EXPECT_GT(dark_shaded, area / 2);
  EXPECT_LT(dark_lit, area / 10);
  EXPECT_GT(teeth_lit, 10);
  EXPECT_GE(teeth_shaded, 0.6 * teeth_lit);
  // The x-ray view's mouth is lit: its rig poses the avatar unshaded.
  const Rendered xray = Render(state, "jawOpen0.35-xray", View::kSideTranslucent);
  const Rendered xray_lit = [&] {
    Ict().Pose(state, false);
    SceneOptions o;
    o.view = View::kSideTranslucent;
    Rendered r;
    r.image = Renderer().Render(GltfAvatarScene(Ict(), state.head, o, kWidth, kHeight));
    return r;
  }();
  int differing = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < 3 * kWidth; ++x)
      differing += xray.image.row(y)[x] != xray_lit.image.row(y)[x];
  EXPECT_EQ(differing, 0);
}

TEST(IctRender, LipsAndBrowsArePaintedWhereItsLandmarksAre) {
  AVP_REQUIRE_ICT();
  const Rendered plain = Render({}, "neutral");
  const Rendered painted = Render({}, "neutral-painted", View::kFront, true);
  // Green over red: the skin's about 0.77, the painted lips' (188, 110, 106) about 0.59.
  const auto hue = [](const Rendered& r, Point2 at) {
    const std::array<double, 3> c = MeanColour(r.image, at, 2);
    return c[1] / c[2];
  };
  const Point2 upper_lip = Mid(painted.Landmark(51), painted.Landmark(62));
  const Point2 lower_lip = Mid(painted.Landmark(66), painted.Landmark(57));
  const Point2 cheek = Mid(painted.Landmark(3), painted.Landmark(31));
  std::printf("green / red: upper lip %.2f (plain %.2f), lower lip %.2f (plain %.2f), cheek %.2f\n",
              hue(painted, upper_lip), hue(plain, upper_lip), hue(painted, lower_lip),
              hue(plain, lower_lip), hue(painted, cheek));
  // Each lip well redder than the same place unpainted (the lower lip's sample lies near its
  // lower edge, where the paint fades: 0.66 there against 0.79 unpainted).
  EXPECT_LT(hue(painted, upper_lip), 0.66);
  EXPECT_LT(hue(painted, lower_lip), hue(plain, lower_lip) - 0.1);
  EXPECT_LT(hue(painted, lower_lip), 0.68);
  EXPECT_GT(hue(plain, upper_lip), 0.70);
  EXPECT_GT(hue(painted, cheek), 0.70);
  EXPECT_NEAR(hue(painted, cheek), hue(plain, cheek), 0.01);
  // The brows: a dark band under each brow's landmark line (5 to about 11 mm below it at the
  // middle of the brow; the outer eye corners are 89.2 mm apart), the forehead above unpainted.
  const double px_per_mm = std::hypot(painted.Landmark(45).x - painted.Landmark(36).x,
                                      painted.Landmark(45).y - painted.Landmark(36).y) /
                           89.2;
  for (const int id : {19, 24}) {
    const Point2 line = painted.Landmark(id);
    const Point2 brow = {line.x, line.y + 8 * px_per_mm};
    const Point2 forehead = {line.x, line.y - 12 * px_per_mm};
    const auto light = [](const Rendered& r, Point2 at) {
      const std::array<double, 3> c = MeanColour(r.image, at, 2);
      return c[0] + c[1] + c[2];
    };
    std::printf("landmark %d: brow %.0f (plain %.0f), forehead %.0f (plain %.0f)\n", id,
                light(painted, brow), light(plain, brow), light(painted, forehead),
                light(plain, forehead));
    EXPECT_LT(light(painted, brow), 0.6 * light(plain, brow)) << id;
    EXPECT_NEAR(light(painted, forehead), light(plain, forehead), 3.0) << id;
  }
}

TEST(IctRender, BlinkCoversTheEyesWithSkin) {
  AVP_REQUIRE_ICT();
  const Rendered open = Render({}, "neutral");
  const Rendered shut = Render(
      With({{Blendshape::kEyeBlinkLeft, 1.0}, {Blendshape::kEyeBlinkRight, 1.0}}), "eyeBlink");
  for (const auto& [first, name] : {std::pair{36, "right"}, std::pair{42, "left"}}) {
    const auto centre = [&](const Rendered& r) {
      return Mid(Mid(r.Landmark(first + 1), r.Landmark(first + 2)),
                 Mid(r.Landmark(first + 4), r.Landmark(first + 5)));
    };
    // Where the open eye's iris is (the lid line of the closed one is lower, with the lashes).
    const Point2 eye = centre(open);
    const double iod = std::abs(open.Landmark(45).x - open.Landmark(36).x);
    const auto skin = MeanColour(open.image, {eye.x, eye.y - 0.25 * iod}, 2);  // the lid above
    const auto like_skin = LikeSkin(skin, 40);
    const int open_skin = CountPixels(open.image, eye, 5, 3, like_skin);
    const int shut_skin = CountPixels(shut.image, eye, 5, 3, like_skin);
    std::printf("%s eye: skin-coloured pixels of 77 at the iris, open %d, blinked %d\n", name,
                open_skin, shut_skin);
    EXPECT_LT(open_skin, 10) << name;
    EXPECT_GT(shut_skin, 70) << name;
  }
}

TEST(IctRender, GazeMovesTheIrises) {
  AVP_REQUIRE_ICT();
  FaceState state;
  state.left_eye.yaw = state.right_eye.yaw = 0.35;  // towards the subject's left: image right
  const Rendered ahead = Render({}, "neutral");
  const Rendered aside = Render(state, "gaze_left");
  const auto iris_x = [](const Rendered& r, int first) {
    const Point2 c = Mid(r.Landmark(first), r.Landmark(first + 3));
    double sum = 0;
    int n = 0;
    for (int y = static_cast<int>(c.y) - 6; y <= static_cast<int>(c.y) + 6; ++y)
      for (int x = static_cast<int>(c.x) - 18; x <= static_cast<int>(c.x) + 18; ++x) {
        const std::uint8_t* p = r.image.row(y) + 3 * x;
        if (Dark(p[0], p[1], p[2])) {
          sum += x;
          ++n;
        }
      }
    return n > 0 ? sum / n : 0.0;
  };
  for (int first : {36, 42}) {
    const double moved = iris_x(aside, first) - iris_x(ahead, first);
    std::printf("eye %d: iris moved %.1f px\n", first, moved);
    EXPECT_GT(moved, 3.0);
  }
}

TEST(IctRender, HeadYawTurnsTheFaceByThatAngle) {
  AVP_REQUIRE_ICT();
  FaceState turned;
  turned.head.ry = 15.0 * kPi / 180.0;
  const Rendered ahead = Render({}, "neutral");
  const Rendered turn = Render(turned, "yaw15");
  // The nose tip's image shift over its distance from the pivot's vertical axis (both in pixels
  // at the nose's depth) is the sine of the turn.
  const gltf::Vec3 nose = *Ict().Landmark(30);
  const gltf::Vec3 pivot = Ict().neck_pivot();
  const double radius_m = std::hypot(nose.x - pivot.x, nose.z - pivot.z);
  const Point2 a = ahead.Landmark(30);
  const Point2 b = turn.Landmark(30);
  const gltf::Vec3 nose_right{nose.x + 0.01f, nose.y, nose.z};
  const double px_per_m = (ahead.Project(nose_right).x - a.x) / 0.01;
  const double angle_deg = std::asin((b.x - a.x) / px_per_m / radius_m) * 180.0 / kPi;
  std::printf("head yaw 15 deg: the nose tip moved %.1f px, a turn of %.1f deg\n", b.x - a.x,
              angle_deg);
  EXPECT_NEAR(std::abs(angle_deg), 15.0, 2.0);
  // Same sense as the built-in head: HeadModelMatrix's rotation.
  const render::Mat4 m = Ict().HeadModelMatrix(turned.head);
  const render::Mat4 builtin = avatar::HeadModelMatrix(turned.head);
  for (int i : {0, 2, 8, 10})
    EXPECT_NEAR(m[static_cast<std::size_t>(i)], builtin[static_cast<std::size_t>(i)], 1e-6);
}

TEST(IctRender, SideViewsFrameTheHeadAndXrayShowsTheMouthInside) {
  AVP_REQUIRE_ICT();
  const FaceState state = With({{Blendshape::kJawOpen, 0.4}});
  const Rendered side = Render(state, "side", View::kSide);
  const Rendered xray = Render(state, "xray", View::kSideTranslucent);
  // Seen from the avatar's right, as the built-in head: the face to the right of the picture.
  const Point2 nose = side.Landmark(30);
  EXPECT_GT(nose.x, 0.5 * kWidth);
  EXPECT_LT(nose.x, 0.9 * kWidth);
  EXPECT_GT(nose.y, 0.3 * kHeight);
  EXPECT_LT(nose.y, 0.7 * kHeight);
  // Behind the lips, the teeth and tongue show through the x-ray's skin, not the side's.
  const Point2 mouth = Mid(side.Landmark(62), side.Landmark(66));
  const Point2 inside{mouth.x - 0.1 * kWidth, mouth.y};
  const int n_side = CountPixels(side.image, inside, 20, 12, NotSkinHue);
  const int n_xray = CountPixels(xray.image, inside, 20, 12, NotSkinHue);
  std::printf("behind the lips, pixels unlike skin: side %d, x-ray %d of 1025\n", n_side, n_xray);
  EXPECT_GT(n_xray, n_side + 200);
}

// The mouth's and eyes' insides are drawn only within their openings' boxes (GltfOpening): the
// pictures must be those of drawing everything, pixel for pixel, in every view and expression.
TEST(IctRender, InsidesLimitedToTheirOpeningsGiveTheSamePicture) {
  AVP_REQUIRE_ICT();
  EXPECT_EQ(Ict().openings().size(), 3u);              // the mouth and the two eye sockets
  EXPECT_EQ(Ict().openings()[0].aperture.size(), 8u);  // the mouth's: landmarks 60-67
  FaceState gaze = With({{Blendshape::kEyeBlinkLeft, 0.4}, {Blendshape::kJawOpen, 0.2}});
  gaze.left_eye = {0.45, 0.3};
  gaze.right_eye = {-0.45, -0.3};
  FaceState turned = With({{Blendshape::kJawOpen, 0.6}, {Blendshape::kMouthFunnel, 0.5}});
  turned.head.ry = 0.5;
  turned.head.rx = -0.3;
  FaceState tongue_forward = With({{Blendshape::kJawOpen, 0.6}});
  tongue_forward.tongue = {0, 3, 3, 3, 3};
  const std::vector<std::pair<FaceState, View>> cases = {
      {{}, View::kFront},
      {With({{Blendshape::kJawOpen, 1.0}}), View::kFront},
      {With({{Blendshape::kJawOpen, 0.5}, {Blendshape::kMouthFunnel, 1.0}}), View::kFront},
      {With({{Blendshape::kJawOpen, 0.3}, {Blendshape::kMouthPucker, 1.0}}), View::kFront},
      {With({{Blendshape::kMouthSmileLeft, 1.0},
             {Blendshape::kMouthSmileRight, 1.0},
             {Blendshape::kMouthUpperUpLeft, 1.0},
             {Blendshape::kMouthUpperUpRight, 1.0},
             {Blendshape::kMouthLowerDownLeft, 1.0},
             {Blendshape::kMouthLowerDownRight, 1.0}}),
       View::kFront},
      {With({{Blendshape::kJawOpen, 0.4},
             {Blendshape::kMouthRollLower, 1.0},
             {Blendshape::kMouthRollUpper, 1.0},
             {Blendshape::kJawLeft, 1.0}}),
       View::kFront},
      {With({{Blendshape::kMouthStretchLeft, 1.0},
             {Blendshape::kMouthStretchRight, 1.0},
             {Blendshape::kJawForward, 1.0},
             {Blendshape::kJawOpen, 0.7},
             {Blendshape::kEyeWideLeft, 1.0},
             {Blendshape::kEyeWideRight, 1.0}}),
       View::kFront},
      {gaze, View::kFront},
      {turned, View::kFront},
      {tongue_forward, View::kFront},
      {With({{Blendshape::kJawOpen, 1.0}}), View::kSide},
      {turned, View::kSide},
  };
  int limited_items = 0;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const auto& [state, view] = cases[c];
    Ict().Pose(state);
    SceneOptions options;
    options.view = view;
    render::Scene scene = GltfAvatarScene(Ict(), state.head, options, kWidth, kHeight);
    const Image limited = Renderer().Render(scene);
    for (render::DrawItem& item : scene.items) {
      limited_items += item.scissor.has_value();
      item.scissor.reset();
    }
    const Image whole = Renderer().Render(scene);
    int differing = 0;
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < 3 * kWidth; ++x) differing += limited.row(y)[x] != whole.row(y)[x];
    EXPECT_EQ(differing, 0) << "case " << c;
    if (differing > 0 && std::getenv("AVP_RENDER_DIR") != nullptr) {
      video::SaveImage(fs::path(std::getenv("AVP_RENDER_DIR")) /
                           ("ict-openings-" + std::to_string(c) + "-limited.png"),
                       limited);
      video::SaveImage(fs::path(std::getenv("AVP_RENDER_DIR")) /
                           ("ict-openings-" + std::to_string(c) + "-whole.png"),
                       whole);
    }
  }
  // The mouth socket, gums and tongue, teeth, the eye sockets, scleras and irises, every time.
  EXPECT_EQ(limited_items, 9 * static_cast<int>(cases.size()));
  // The x-ray view, its skin translucent, limits nothing.
  SceneOptions xray;
  xray.view = View::kSideTranslucent;
  for (const render::DrawItem& item : GltfAvatarScene(Ict(), {}, xray, kWidth, kHeight).items) {
    EXPECT_FALSE(item.scissor.has_value());
  }
}

// The tongue: the texture island of "Gums and tongue" that the jaw carries and that reaches
// furthest back; its rim (where it joins the floor of the mouth) is at the bottom, behind the tip.
TEST(IctTongue, IsTheJawCarriedIslandOfTheGumsAndTongue) {
  AVP_REQUIRE_ICT();
  ASSERT_TRUE(Ict().tongue().has_value());
  const avatar::GltfTongue& tongue = *Ict().tongue();
  const avatar::GltfPart& part = Ict().parts()[tongue.part];
  EXPECT_EQ(Ict().asset().primitives[static_cast<std::size_t>(part.primitive)].name,
            "Gums and tongue");
  EXPECT_EQ(tongue.vertices.size(), 481u);  // of the primitive's 3362
  Ict().Pose({});
  float lo_x = 1, hi_x = -1, lo_z = 1, hi_z = -1, hi_y = -1;
  for (std::uint32_t v : tongue.vertices) {
    const float* p = part.mesh.vertices[v].position;
    lo_x = std::min(lo_x, p[0]);
    hi_x = std::max(hi_x, p[0]);
    lo_z = std::min(lo_z, p[2]);
    hi_z = std::max(hi_z, p[2]);
    hi_y = std::max(hi_y, p[1]);
  }
  std::printf("tongue: %zu vertices, x %.1f..%.1f mm, z %.1f..%.1f mm, top y %.1f mm; rim %zu\n",
              tongue.vertices.size(), 1e3 * lo_x, 1e3 * hi_x, 1e3 * lo_z, 1e3 * hi_z, 1e3 * hi_y,
              tongue.rim.size());
  EXPECT_LT(hi_x - lo_x, 0.045f);  // narrower than the lower gums' arch (66 mm)
  EXPECT_GT(hi_z - lo_z, 0.055f);  // root to tip
  ASSERT_FALSE(tongue.rim.empty());
  for (std::uint32_t v : tongue.rim) {
    const float* p = part.mesh.vertices[v].position;
    EXPECT_LT(p[1], hi_y - 0.015f);  // at the bottom
    EXPECT_LT(p[2], hi_z - 0.03f);   // well behind the tip
  }
}

// Geometric, independently of the rig's voxel grid: at every corner of the parameter box (+-3
// on all five) and three jaw openings, every tongue vertex is inside the mouth socket (the
// posed lining, closed across the lips) and behind the front teeth: within 60 degrees of straight
// ahead from the tongue's centre seen from above, no further out than the nearest posed tooth
// point in its direction, or than the asset has it at that jaw opening; further round, the
// tongue's sides lie over the molars' inner cusps and the socket holds them.
TEST(IctTongue, StaysInsideTheMouthAndBehindTheTeethAtEveryCorner) {
  AVP_REQUIRE_ICT();
  ASSERT_TRUE(Ict().tongue().has_value());
  const avatar::GltfTongue& tongue = *Ict().tongue();
  std::size_t socket = 0, teeth = 0;
  for (std::size_t i = 0; i < Ict().parts().size(); ++i) {
    const std::string& name =
        Ict().asset().primitives[static_cast<std::size_t>(Ict().parts()[i].primitive)].name;
    if (name == "Mouth socket") socket = i;
    if (name == "Teeth") teeth = i;
  }
  const auto positions = [](const render::Mesh& mesh) {
    std::vector<gltf::Vec3> out;
    for (const render::Vertex& v : mesh.vertices) {
      out.push_back({v.position[0], v.position[1], v.position[2]});
    }
    return out;
  };
  Ict().Pose({});
  double cx = 0, cz = 0;
  for (std::uint32_t v : tongue.vertices) {
    cx += Ict().parts()[tongue.part].mesh.vertices[v].position[0] / tongue.vertices.size();
    cz += Ict().parts()[tongue.part].mesh.vertices[v].position[2] / tongue.vertices.size();
  }
  int poses = 0, outside_socket = 0;
  double worst_forward_mm = 0;
  std::array<double, 180> rest_reach;  // the rest tongue's, per direction, at this jaw opening
  const auto bin = [&](double x, double z) {
    return std::clamp(static_cast<int>((std::atan2(z - cz, x - cx) + kPi) / (2 * kPi) * 180), 0,
                      179);
  };
  double tip_travel_mm = 0;
  for (double jaw : {0.0, 0.5, 1.0}) {
    rest_reach.fill(0.0);
    for (int corner = -1; corner < 32; ++corner) {
      FaceState state = With({{Blendshape::kJawOpen, jaw}});
      double* parameters[5] = {&state.tongue.jh, &state.tongue.tb, &state.tongue.td,
                               &state.tongue.ttv, &state.tongue.tth};
      for (int k = 0; k < 5 && corner >= 0; ++k) *parameters[k] = (corner >> k & 1) ? 3.0 : -3.0;

      Ict().Pose(state);
      if (corner < 0) {  // the directions are taken about the tongue's centre at this opening
        cx = cz = 0;
        for (std::uint32_t v : tongue.vertices) {
          cx += Ict().parts()[tongue.part].mesh.vertices[v].position[0] / tongue.vertices.size();
          cz += Ict().parts()[tongue.part].mesh.vertices[v].position[2] / tongue.vertices.size();
        }
      }
      const render::Mesh& lining = Ict().parts()[socket].mesh;
      const std::vector<gltf::Vec3> lining_points = positions(lining);
      std::vector<std::array<gltf::Vec3, 3>> closed = gltf::CapLoops(lining_points, lining.indices);
      for (std::size_t t = 0; t + 2 < lining.indices.size(); t += 3) {
        closed.push_back({lining_points[lining.indices[t]], lining_points[lining.indices[t + 1]],
                          lining_points[lining.indices[t + 2]]});
      }
      const gltf::ClosedSurface mouth(std::move(closed));
      std::array<double, 180> lingual;
      lingual.fill(1e30);
      for (const render::Vertex& t : Ict().parts()[teeth].mesh.vertices) {
        double& r = lingual[static_cast<std::size_t>(bin(t.position[0], t.position[2]))];
        r = std::min(r, std::hypot(t.position[0] - cx, t.position[2] - cz));
      }
      for (std::uint32_t v : tongue.vertices) {
        const float* p = Ict().parts()[tongue.part].mesh.vertices[v].position;
        outside_socket += !mouth.Contains({p[0], p[1], p[2]});
        // In the front sector seen from above, no further from the tongue's centre than the
        // nearest posed tooth point in its direction (2-degree bins), or (by 1 mm) than the
        // tongue at rest at this jaw opening (the asset tucks the tip under the lower incisors).
        const double radius = std::hypot(p[0] - cx, p[2] - cz);
        if (p[2] - cz < 0.5 * radius) continue;
        const std::size_t b = static_cast<std::size_t>(bin(p[0], p[2]));
        if (corner < 0) {
          for (std::size_t d : {b + 179, b, b + 1}) {
            rest_reach[d % 180] = std::max(rest_reach[d % 180], radius);
          }
        } else {
          worst_forward_mm =
              std::max(worst_forward_mm, 1e3 * (radius - std::max(lingual[b], rest_reach[b])));
        }
      }
      ++poses;
    }
  }
  // The parameters do move it: the tip (its rest vertex nearest the front) between the corners.
  std::uint32_t tip = tongue.vertices.front();
  Ict().Pose({});
  const render::Mesh& mesh = Ict().parts()[tongue.part].mesh;
  for (std::uint32_t v : tongue.vertices) {
    if (mesh.vertices[v].position[2] > mesh.vertices[tip].position[2]) tip = v;
  }
  FaceState up, down;
  up.tongue.ttv = up.tongue.tb = 3;
  down.tongue.ttv = down.tongue.tb = -3;
  Ict().Pose(up);
  const std::array<float, 3> a = {mesh.vertices[tip].position[0], mesh.vertices[tip].position[1],
                                  mesh.vertices[tip].position[2]};
  Ict().Pose(down);
  tip_travel_mm =
      1e3 * std::hypot(a[0] - mesh.vertices[tip].position[0], a[1] - mesh.vertices[tip].position[1],
                       a[2] - mesh.vertices[tip].position[2]);
  std::printf(
      "%d poses x %zu tongue vertices: outside the mouth socket %d; furthest beyond the teeth's "
      "outline and the rest tongue's reach %.1f mm; the tip travels %.1f mm between TTV = TB = "
      "-3 and +3\n",
      poses, tongue.vertices.size(), outside_socket, worst_forward_mm, tip_travel_mm);
  EXPECT_EQ(outside_socket, 0);
  // Not nothing: the rig holds the tongue in the jaw's frame on a 1 mm grid of the rest pose,
  // this measures it against the posed teeth; with the jaw open and the tongue lagging it (JH)
  // the two differ by up to 3 mm. Unclamped, TTH = +3 alone would put the tip 8 mm past.
  EXPECT_LT(worst_forward_mm, 3.5);
  EXPECT_GT(tip_travel_mm, 10.0);
}

// The x-ray view shows the tongue moving against the palate and teeth: raised (TTV, TD) its tip
// and dorsum reach up towards the palate, lowered they fall away; look at the PNGs.
TEST(IctTongue, TheXrayViewShowsTheTongueMove) {
  AVP_REQUIRE_ICT();
  FaceState rest = With({{Blendshape::kJawOpen, 0.25}});
  FaceState raised = rest, lowered = rest, back = rest;
  raised.tongue = {0, 1, 3, 3, 1};     // tip up behind the upper teeth, dorsum up: /t/, /l/
  lowered.tongue = {0, 0, -3, -3, 0};  // flat, the tip down: /a/
  back.tongue = {0, -3, 3, -2, -3};    // body back and bunched: /k/, /u/
  const Rendered r_rest = Render(rest, "xray-tongue-rest", View::kSideTranslucent);
  const Rendered r_raised = Render(raised, "xray-tongue-raised", View::kSideTranslucent);
  const Rendered r_lowered = Render(lowered, "xray-tongue-lowered", View::kSideTranslucent);
  const Rendered r_back = Render(back, "xray-tongue-back", View::kSideTranslucent);
  // Pixels that change around the mouth's inside (between the nose and the chin, behind the lips).
  const Point2 lips = Mid(r_rest.Landmark(62), r_rest.Landmark(66));
  const auto changed = [&](const Rendered& a, const Rendered& b) {
    int n = 0;
    for (int y = static_cast<int>(lips.y) - 60; y <= static_cast<int>(lips.y) + 40; ++y)
      for (int x = static_cast<int>(lips.x) - 160; x <= static_cast<int>(lips.x); ++x) {
        const std::uint8_t* p = a.image.row(y) + 3 * x;
        const std::uint8_t* q = b.image.row(y) + 3 * x;
        n += std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 30;
      }
    return n;
  };
  const int n_raised = changed(r_rest, r_raised), n_lowered = changed(r_rest, r_lowered),
            n_back = changed(r_rest, r_back);
  std::printf("x-ray pixels changed behind the lips: raised %d, lowered %d, back %d\n", n_raised,
              n_lowered, n_back);
  EXPECT_GT(n_raised, 300);
  EXPECT_GT(n_lowered, 300);
  EXPECT_GT(n_back, 300);
}

TEST(IctRender, OurTrackerFindsTheRenderedFaceAndItsLips) {
  AVP_REQUIRE_ICT();
  auto tracker = tracking::CreateFaceTracker({});
  const auto track = [&](const Rendered& r) {
    tracker->Reset();
    Frame frame;
    frame.image = r.image;
    return tracker->Track(frame);
  };
  const auto gap = [](const TrackRecord& t) {
    return std::hypot(t.landmarks[66].x - t.landmarks[62].x, t.landmarks[66].y - t.landmarks[62].y);
  };
  const Rendered neutral = Render({}, "neutral");
  const Rendered open = Render(With({{Blendshape::kJawOpen, 1.0}}), "jawOpen");
  const Rendered closed =
      Render(With({{Blendshape::kJawOpen, 0.3}, {Blendshape::kMouthClose, 0.3}}),
             "jawOpen0.3_mouthClose0.3");
  const TrackRecord t_neutral = track(neutral);
  const TrackRecord t_open = track(open);
  const TrackRecord t_closed = track(closed);
  ASSERT_TRUE(t_neutral.success);
  ASSERT_TRUE(t_open.success);
  ASSERT_TRUE(t_closed.success);
  // The tracked nose tip lies near the rendered one.
  const Point2 nose = neutral.Landmark(30);
  const double iod = std::hypot(neutral.Landmark(45).x - neutral.Landmark(36).x,
                                neutral.Landmark(45).y - neutral.Landmark(36).y);
  const double nose_error =
      std::hypot(t_neutral.landmarks[30].x - nose.x, t_neutral.landmarks[30].y - nose.y);
  std::printf(
      "tracked: nose tip %.1f px from the mesh's (%.2f IOD); lip gap 62-66 neutral %.1f, "
      "jawOpen %.1f, jawOpen = mouthClose = 0.3 %.1f px\n",
      nose_error, nose_error / iod, gap(t_neutral), gap(t_open), gap(t_closed));
  EXPECT_LT(nose_error, 0.15 * iod);
  EXPECT_GT(gap(t_open), gap(t_closed) + 10.0);
}

}  // namespace
}  // namespace avp::puppet

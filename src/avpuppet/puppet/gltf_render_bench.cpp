// Milliseconds per frame of the ICT head (CPU morph + pose, then render) beside the built-in
// head, at 720x576, in one process and one renderer: not a test.
//
//   build/release/src/avpuppet/puppet/gltf_render_bench [avatar.glb] [frames] [front|side|xray]
//       [msaa: 0, the render job's default (it antialiases with FXAA after), or 2, 4, 8]
//
// Without a file, the ICT head of the data folder ($AVP_DATA_DIR, else ../shared/data).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "avpuppet/avatar/gltf_avatar.h"
#include "avpuppet/avatar/head.h"
#include "avpuppet/core/data_dir.h"
#include "avpuppet/puppet/avatar_scene.h"
#include "avpuppet/puppet/gltf_scene.h"
#include "avpuppet/render/renderer.h"

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct Timing {
  double pose_ms = 0, render_ms = 0;
};

// A speech-like cycle: jaw, lips and lids moving, the head turning a little.
double Phase(int frame) { return 0.5 + 0.5 * std::sin(frame * 0.35); }

}  // namespace

int main(int argc, char** argv) {
  try {
    avp::render::KeepFreedMemoryInTheHeap();
    std::filesystem::path glb;
    if (argc > 1) {
      glb = argv[1];
    } else if (const auto data = avp::FindDataDir()) {
      glb = *data / "avatars" / "ict-face" / "ict-face.glb";
    } else {
      std::fprintf(stderr, "gltf_render_bench: no data folder; give an avatar file\n");
      return 2;
    }
    const int frames = argc > 2 ? std::atoi(argv[2]) : 100;
    avp::puppet::SceneOptions scene_options;
    scene_options.view = avp::puppet::ParseView(argc > 3 ? argv[3] : "front");
    avp::render::RendererOptions ro;
    ro.width = 720;
    ro.height = 576;
    ro.msaa = argc > 4 ? std::atoi(argv[4]) : 0;  // the render job's default: none, then FXAA
    auto renderer = avp::render::Renderer::Create(ro);

    const auto load_start = Clock::now();
    auto gltf = avp::avatar::GltfAvatar::Load(glb);
    const double load_ms = Ms(Clock::now() - load_start);
    // What a render thread pays for its own copy of the avatar loaded once (AvatarRig::Create).
    const auto clone_start = Clock::now();
    gltf = gltf->Clone();
    const double clone_ms = Ms(Clock::now() - clone_start);
    avp::avatar::Head head;

    Timing builtin, ict;
    for (int warmup_and_run = 0; warmup_and_run < 2; ++warmup_and_run) {
      builtin = ict = {};
      const int n = warmup_and_run == 0 ? 5 : frames;
      for (int f = 0; f < n; ++f) {
        const double p = Phase(f);
        avp::avatar::AvatarControls controls;
        controls.jaw_deg = 15.0 * p;
        controls.lip_rounding = p - 0.5;
        controls.eyelid.left = controls.eyelid.right = f % 20 == 0 ? 1.0 : 0.0;
        controls.head.ry = 0.1 * (p - 0.5);
        auto t0 = Clock::now();
        const avp::avatar::HeadMeshes& meshes = head.Pose(controls);
        auto t1 = Clock::now();
        renderer->Render(
            avp::puppet::AvatarScene(meshes, controls.head, scene_options, ro.width, ro.height));
        auto t2 = Clock::now();
        builtin.pose_ms += Ms(t1 - t0);
        builtin.render_ms += Ms(t2 - t1);

        avp::FaceState state;
        auto set = [&](avp::Blendshape b, double w) {
          state.blendshapes[static_cast<std::size_t>(b)] = w;
        };
        set(avp::Blendshape::kJawOpen, 0.5 * p);
        set(avp::Blendshape::kMouthClose, 0.2 * (1 - p));
        set(avp::Blendshape::kMouthFunnel, 0.4 * (1 - p));
        set(avp::Blendshape::kMouthPucker, 0.3 * p);
        set(avp::Blendshape::kBrowInnerUp, 0.3 * p);
        set(avp::Blendshape::kEyeBlinkLeft, f % 20 == 0 ? 1.0 : 0.0);
        set(avp::Blendshape::kEyeBlinkRight, f % 20 == 0 ? 1.0 : 0.0);
        state.left_eye.yaw = state.right_eye.yaw = 0.2 * (p - 0.5);
        state.head.ry = 0.1 * (p - 0.5);
        t0 = Clock::now();
        gltf->Pose(state);
        t1 = Clock::now();
        renderer->Render(
            avp::puppet::GltfAvatarScene(*gltf, state.head, scene_options, ro.width, ro.height));
        t2 = Clock::now();
        ict.pose_ms += Ms(t1 - t0);
        ict.render_ms += Ms(t2 - t1);
      }
      if (warmup_and_run == 1) {
        const auto print = [&](const char* name, const Timing& t, std::size_t triangles) {
          std::printf("%-10s %6zu triangles: pose %6.2f ms + render %6.2f ms = %6.2f ms/frame\n",
                      name, triangles, t.pose_ms / n, t.render_ms / n,
                      (t.pose_ms + t.render_ms) / n);
        };
        std::printf(
            "%s, %s, 720x576, %d frames, view %s, %dx MSAA; %s loaded in %.0f ms, cloned in %.1f "
            "ms\n",
            renderer->backend().c_str(), renderer->gl_renderer().c_str(), n,
            argc > 3 ? argv[3] : "front", ro.msaa, glb.filename().string().c_str(), load_ms,
            clone_ms);
        print("built-in", builtin, head.Pose({}).TriangleCount());
        print(glb.filename().string().c_str(), ict, gltf->asset().TriangleCount());
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gltf_render_bench: %s\n", e.what());
    return 1;
  }
}

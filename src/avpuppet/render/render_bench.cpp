// render_bench: frames per second of the offscreen renderer on the puppet's workload.
//
// A 15,000-triangle sphere, by default 500 px across in a 720x576 frame (48 % of its pixels: a
// close-up face), is deformed and re-uploaded every frame, as the talking head will be, and
// rendered with each backend, opaque and as a translucent skin over an opaque inner sphere (the
// tongue-through-skin case), each two-sided (back faces drawn too, as an open face mesh needs;
// for a closed sphere that doubles the fragment work, the worst case) and with back faces
// culled (what a closed mesh allows). Only Render() is timed; deforming the mesh is not.
// Frames/s are wall-clock and suffer from anything else running on the machine; CPU ms/frame
// (all threads of the process) is steadier. Last, FXAA (render/fxaa.h) on one rendered picture,
// against copying it.
//
// Usage: render_bench [frames=200] [msaa=4] [width=720] [height=576] [diameter_px=500]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <exception>
#include <numbers>
#include <string>
#include <vector>

#include "avpuppet/render/fxaa.h"
#include "avpuppet/render/primitives.h"
#include "avpuppet/render/renderer.h"

namespace {

using avp::render::Mesh;

// Ripples the base sphere radially, a different shape each frame, and sets the normals to
// the analytic normals of the base sphere tilted by the ripple's gradient (near enough).
void Deform(const Mesh& base, int frame, Mesh& out) {
  const float t = 0.15f * static_cast<float>(frame);
  for (std::size_t i = 0; i < base.vertices.size(); ++i) {
    const auto& v = base.vertices[i];
    const float x = v.position[0], y = v.position[1], z = v.position[2];
    const float ripple = 0.04f * std::sin(6.0f * y + t) * std::cos(5.0f * x - 0.7f * t);
    const float r = 1.0f + ripple;
    auto& w = out.vertices[i];
    w.position[0] = r * x;
    w.position[1] = r * y;
    w.position[2] = r * z;
    const float gx = -0.2f * std::sin(6.0f * y + t) * std::sin(5.0f * x - 0.7f * t);
    const float gy = 0.24f * std::cos(6.0f * y + t) * std::cos(5.0f * x - 0.7f * t);
    w.normal[0] = x - gx;
    w.normal[1] = y - gy;
    w.normal[2] = z;
  }
}

// CPU time of the whole process (llvmpipe's rasteriser threads included), seconds.
double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Timing {
  double frames_per_second = 0;
  double cpu_ms_per_frame = 0;  // all threads: what a frame costs the machine's two cores
};

Timing TimeRenders(avp::render::Renderer& renderer, avp::render::Scene& scene, const Mesh& base,
                   Mesh& deformed, int frames) {
  double wall = 0;
  double cpu = 0;
  for (int frame = 0; frame < frames; ++frame) {
    Deform(base, frame, deformed);
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = ProcessCpuSeconds();
    const avp::Image image = renderer.Render(scene);
    cpu += ProcessCpuSeconds() - cpu_start;
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (image.empty()) throw std::runtime_error("empty image");
  }
  return {frames / wall, 1000.0 * cpu / frames};
}

}  // namespace

int main(int argc, char** argv) {
  avp::render::KeepFreedMemoryInTheHeap();
  try {
    const int frames = argc > 1 ? std::stoi(argv[1]) : 200;
    avp::render::RendererOptions options;
    if (argc > 2) options.msaa = std::stoi(argv[2]);
    if (argc > 3) options.width = std::stoi(argv[3]);
    if (argc > 4) options.height = std::stoi(argv[4]);
    const double diameter_px = argc > 5 ? std::stod(argv[5]) : 500.0;

    const Mesh base = avp::render::MakeSphere(76, 100, {0.80f, 0.55f, 0.45f, 1.0f});
    Mesh deformed = base;
    const Mesh inner = avp::render::MakeSphere(24, 32, {0.70f, 0.15f, 0.20f, 1.0f});
    std::printf(
        "mesh: %zu triangles, %zu vertices, re-uploaded every frame, %.0f px across; %dx%d, "
        "msaa %d\n",
        base.indices.size() / 3, base.vertices.size(), diameter_px, options.width, options.height,
        options.msaa);

    avp::render::Scene scene;
    // The distance at which the unit sphere's silhouette is diameter_px tall: its angular
    // radius asin(1 / d) against the half field of view.
    const double half_fov = 0.5 * scene.camera.fov_y_deg * std::numbers::pi / 180.0;
    const double tan_radius = diameter_px / options.height * std::tan(half_fov);
    const auto distance = static_cast<float>(std::sqrt(1.0 + 1.0 / (tan_radius * tan_radius)));
    scene.camera.eye = {0, 0, distance};
    scene.camera.near_plane = 1;
    scene.camera.far_plane = distance + 5;
    scene.background = {0.2f, 0.2f, 0.25f};

    for (const char* backend : {"egl", "osmesa"}) {
      options.backend = backend;
      std::unique_ptr<avp::render::Renderer> renderer;
      try {
        renderer = avp::render::Renderer::Create(options);
      } catch (const std::exception& e) {
        std::printf("%-6s unavailable: %s\n", backend, e.what());
        continue;
      }
      std::printf("%-6s %s\n", backend, renderer->gl_renderer().c_str());
      const auto run = [&](const char* what, std::vector<avp::render::DrawItem> items) {
        scene.items = std::move(items);
        renderer->Render(scene);  // llvmpipe compiles its shader variants on first use
        const Timing timing = TimeRenders(*renderer, scene, base, deformed, frames);
        std::printf("  %-22s %6.1f frames/s  %6.2f ms/frame  %6.2f CPU ms/frame  (%d frames)\n",
                    what, timing.frames_per_second, 1000.0 / timing.frames_per_second,
                    timing.cpu_ms_per_frame, frames);
      };
      run("opaque, two-sided", {{&deformed}});
      avp::render::DrawItem culled{&deformed};
      culled.cull_back_faces = true;
      run("opaque, culled", {culled});
      const avp::render::DrawItem tongue{&inner, avp::render::ScaleTranslate(0.6f, {0, 0, 0})};
      const avp::render::DrawItem skin{&deformed, avp::render::kIdentity, 0.6f};
      run("translucent, two-sided", {tongue, skin});
      avp::render::DrawItem culled_skin = skin;
      culled_skin.cull_back_faces = true;
      run("translucent, culled", {tongue, culled_skin});
      // FXAA (what the render job does instead of multisampling) on this rendered picture,
      // against copying the picture, in the same process.
      scene.items = {{&deformed}};
      const avp::Image picture = renderer->Render(scene);
      const auto time_ms = [&](auto&& work) {
        std::vector<double> ms;
        for (int i = 0; i < 30; ++i) {
          avp::Image copy = picture;
          const auto t0 = std::chrono::steady_clock::now();
          work(copy);
          ms.push_back(
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                  .count());
        }
        std::sort(ms.begin(), ms.end());
        return ms[ms.size() / 2];
      };
      const double copy_ms = time_ms([](avp::Image& image) { avp::Image again = image; });
      const double fxaa_ms = time_ms([](avp::Image& image) { avp::render::Fxaa(image); });
      std::printf("  %-22s %6.2f ms/frame (median of 30; copying the picture %.2f ms: %.1fx)\n",
                  "FXAA on the picture", fxaa_ms, copy_ms, fxaa_ms / std::max(copy_ms, 1e-6));
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_bench: %s\n", e.what());
    return 1;
  }
}

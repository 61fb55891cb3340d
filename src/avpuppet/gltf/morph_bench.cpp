// gltf_morph_bench: milliseconds per CPU morph (Morpher::Apply) of a glTF avatar, by default
// the ICT face from the data folder: with a few speech targets non-zero (what a frame of
// speech drives) and with every target non-zero (the worst case), the weights changing every
// frame. Prints the median and the 90th percentile over the frames of wall-clock time, and the
// median of the thread's CPU time (steadier when other work shares the cores); asserts nothing.
//
// Usage: gltf_morph_bench [avatar.glb] [frames=500]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <string>
#include <vector>

#include "avpuppet/core/data_dir.h"
#include "avpuppet/gltf/gltf_loader.h"
#include "avpuppet/gltf/morph.h"

namespace {

using avp::gltf::AvatarAsset;
using avp::gltf::Morpher;
using Clock = std::chrono::steady_clock;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

// Times `frames` Apply calls; the weights of `active` targets follow out-of-phase sines.
void Run(const AvatarAsset& asset, const std::vector<int>& active, int frames, const char* label) {
  Morpher morpher(asset);
  std::vector<float> weights(asset.targets.size(), 0.0f);
  std::vector<double> ms, cpu_ms;
  std::size_t moved = 0;
  for (int f = 0; f < frames; ++f) {
    for (std::size_t k = 0; k < active.size(); ++k) {
      weights[static_cast<std::size_t>(active[k])] =
          0.5f + 0.5f * std::sin(0.2f * static_cast<float>(f) + static_cast<float>(k));
    }
    const auto start = Clock::now();
    const double cpu_start = ThreadCpuMs();
    morpher.Apply(weights);
    cpu_ms.push_back(ThreadCpuMs() - cpu_start);
    ms.push_back(Ms(Clock::now() - start));
    moved = morpher.moved_vertices();
  }
  std::sort(ms.begin(), ms.end());
  std::sort(cpu_ms.begin(), cpu_ms.end());
  std::printf("%-28s %2zu targets %6zu vertices moved: median %.3f ms, p90 %.3f ms, CPU %.3f ms\n",
              label, active.size(), moved, ms[ms.size() / 2], ms[ms.size() * 9 / 10],
              cpu_ms[cpu_ms.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string path;
    if (argc > 1) {
      path = argv[1];
    } else if (const auto data = avp::FindDataDir()) {
      path = (*data / "avatars" / "ict-face" / "ict-face.glb").string();
    } else {
      std::fprintf(stderr, "gltf_morph_bench: no avatar given and no data folder found\n");
      return 1;
    }
    const int frames = argc > 2 ? std::max(1, std::atoi(argv[2])) : 500;
    const auto start = Clock::now();
    const AvatarAsset asset = avp::gltf::LoadAvatarAsset(path);
    std::printf("%s: %zu primitives, %zu vertices, %zu triangles, %zu targets; loaded in %.0f ms\n",
                path.c_str(), asset.primitives.size(), asset.VertexCount(), asset.TriangleCount(),
                asset.targets.size(), Ms(Clock::now() - start));
    std::vector<int> speech;
    for (const char* name :
         {"jawOpen", "mouthClose", "mouthFunnel", "eyeBlink_L", "eyeBlink_R", "browInnerUp_L"}) {
      if (const int t = asset.FindTarget(name); t >= 0) speech.push_back(t);
    }
    if (speech.empty()) {
      for (int t = 0; t < static_cast<int>(asset.targets.size()) && t < 6; ++t) speech.push_back(t);
    }
    std::vector<int> all(asset.targets.size());
    for (std::size_t t = 0; t < all.size(); ++t) all[t] = static_cast<int>(t);
    Run(asset, speech, frames, "few targets (speech frame)");
    Run(asset, all, frames, "every target");
    Run(asset, {}, frames, "no targets (restore only)");
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gltf_morph_bench: %s\n", e.what());
    return 1;
  }
}

// vmc_send_frames HOST:PORT FRAMES: sends FRAMES known face states as VMC bundles, 20 ms apart,
// for vmc_oscdump_test.py, which computes the same states (KnownState) and checks what a real
// receiver got. Prints the sender's one-line report on stderr.
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>

#include "avpuppet/live/osc_sender.h"

namespace {

// Frame k: blendshape i weighs ((i + k) mod 10) / 10; the head turns 0.05k, -0.03k, 0.02k rad
// (pitch, yaw, roll) and moves k, -2k, 3k mm; the time is k / 25 s.
avp::FaceState KnownState(int k) {
  avp::FaceState s;
  for (int i = 0; i < avp::kBlendshapeCount; ++i)
    s.blendshapes[static_cast<std::size_t>(i)] = ((i + k) % 10) / 10.0;
  s.head = {0.05 * k, -0.03 * k, 0.02 * k, 1.0 * k, -2.0 * k, 3.0 * k};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: vmc_send_frames HOST:PORT FRAMES\n");
    return 2;
  }
  try {
    avp::live::VmcSender sender(avp::live::ParseEndpoint(argv[1], "HOST:PORT"));
    const int frames = std::stoi(argv[2]);
    for (int k = 0; k < frames; ++k) {
      sender.Send(KnownState(k), k / 25.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::fprintf(stderr, "%s\n", sender.Report().c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vmc_send_frames: %s\n", e.what());
    return 1;
  }
  return 0;
}

#include "avpuppet/puppet/puppet_bench.h"

#include <chrono>
#include <system_error>

#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/render/fxaa.h"
#include "avpuppet/render/renderer.h"
#include "avpuppet/video/video_source.h"

namespace avp::puppet {

PuppetBench BenchPuppet(const std::filesystem::path& clip,
                        const tracking::TrackingOptions& tracking, const RenderJobOptions& options,
                        const std::vector<BenchAvatar>& avatars,
                        const std::filesystem::path& scratch) {
  using SteadyClock = std::chrono::steady_clock;
  const auto since = [](SteadyClock::time_point t) {
    return std::chrono::duration<double>(SteadyClock::now() - t).count();
  };
  PuppetBench bench;

  // Decode only.
  video::SourceOptions source;
  source.path = clip.string();
  {
    auto stream = video::VideoSource::Open(source);
    bench.width = stream->Info().width;
    bench.height = stream->Info().height;
    Frame frame;
    const auto t = SteadyClock::now();
    int n = 0;
    while (stream->Read(&frame)) ++n;
    bench.decode_fps = n / since(t);
  }

  // Track, calibrate, fit: what puppet does before rendering.
  auto tracker = tracking::CreateFaceTracker(tracking);
  const auto t_track = SteadyClock::now();
  const std::vector<articulatory::ParamsRecord> track =
      pipeline::ParamsForInput(clip.string(), {}, tracker.get()).track;
  const double track_seconds = since(t_track);
  bench.frames = static_cast<int>(track.size());
  bench.track_fps = bench.frames / track_seconds;

  const double fps = bench.fps = TrackFps(track);
  for (const BenchAvatar& variant : avatars) {
    const AvatarChoice& choice = variant.avatar;
    RenderJobOptions job = options;
    job.avatar = choice;
    job.msaa = variant.msaa;
    AvatarBench row;
    row.avatar = choice.name;
    // The face states, timed over a few repeats (one is a few milliseconds).
    constexpr int kRepeats = 5;
    std::vector<FaceState> states;
    const auto t_states = SteadyClock::now();
    for (int k = 0; k < kRepeats; ++k)
      states = avatar::FaceStatesForTrack(track, options.mapping, options.manipulations,
                                          options.aperture, choice.retarget.get());
    row.states_over_track = since(t_states) / kRepeats / track_seconds;
    // Render only, on this thread.
    {
      render::RendererOptions ro;
      ro.width = options.width;
      ro.height = options.height;
      ro.msaa = job.msaa;
      ro.backend = options.backend;
      auto renderer = render::Renderer::Create(ro);
      bench.backend = renderer->backend() + " (" + renderer->gl_renderer() + ")";
      const std::unique_ptr<AvatarRig> rig = AvatarRig::Create(choice);
      renderer->Render(rig->Pose(states.front(), options.scene, options.width,
                                 options.height));  // warm-up
      const auto t = SteadyClock::now();
      for (const FaceState& state : states) {
        Image image =
            renderer->Render(rig->Pose(state, options.scene, options.width, options.height));
        if (job.msaa == 0 && job.fxaa) render::Fxaa(image);
      }
      row.render_fps = bench.frames / since(t);
    }

    // The render job as puppet runs it: render thread, encode thread, audio mux.
    job.fps = fps;
    job.source = clip;
    job.audio = clip;
    const std::filesystem::path out = scratch / "bench-puppet.mp4";
    const RenderJobResult result = RenderAvatarVideo(track, out, job);
    row.job_fps = bench.frames / result.seconds;
    row.puppet_fps = bench.frames / (track_seconds + result.seconds);
    std::error_code ignored;
    std::filesystem::remove(out, ignored);
    bench.avatars.push_back(row);
  }
  return bench;
}

}  // namespace avp::puppet

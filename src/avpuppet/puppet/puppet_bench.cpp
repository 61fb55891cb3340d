#include "avpuppet/puppet/puppet_bench.h"

#include <chrono>
#include <stdexcept>
#include <system_error>

#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/core/statistics.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/render/fxaa.h"
#include "avpuppet/render/renderer.h"
#include "avpuppet/video/video_source.h"

namespace avp::puppet {

PuppetBench BenchPuppet(const std::filesystem::path& clip,
                        const tracking::TrackingOptions& tracking, const RenderJobOptions& options,
                        const std::vector<BenchAvatar>& avatars,
                        const std::filesystem::path& scratch, int repeats) {
  if (repeats < 1) throw std::invalid_argument("BenchPuppet: repeats must be at least 1");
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

  // Track, calibrate, fit: what puppet does before rendering; timed `repeats` times (the median
  // counts), the track of the first kept.
  auto tracker = tracking::CreateFaceTracker(tracking);
  std::vector<articulatory::ParamsRecord> track;
  std::vector<double> track_runs;
  for (int k = 0; k < repeats; ++k) {
    const auto t_track = SteadyClock::now();
    std::vector<articulatory::ParamsRecord> run =
        pipeline::ParamsForInput(clip.string(), {}, tracker.get()).track;
    track_runs.push_back(since(t_track));
    if (k == 0) track = std::move(run);
  }
  const double track_seconds = Median(track_runs);
  bench.frames = static_cast<int>(track.size());
  bench.track_fps = bench.frames / track_seconds;

  const double fps = bench.fps = TrackFps(track);
  // Each round times every avatar once (render only, then the job), so that a busy moment of
  // the machine falls on all of them; each figure is the median of the rounds.
  struct Runs {
    std::vector<FaceState> states;
    std::vector<double> states_s, render_s, job_s;
  };
  std::vector<Runs> runs(avatars.size());
  for (int round = 0; round < repeats; ++round) {
    for (std::size_t a = 0; a < avatars.size(); ++a) {
      const AvatarChoice& choice = avatars[a].avatar;
      RenderJobOptions job = options;
      job.avatar = choice;
      job.msaa = avatars[a].msaa;
      Runs& r = runs[a];
      // The face states, timed over a few repeats (one is a few milliseconds).
      constexpr int kRepeats = 5;
      const auto t_states = SteadyClock::now();
      for (int k = 0; k < kRepeats; ++k)
        r.states = avatar::FaceStatesForTrack(track, options.mapping, options.manipulations,
                                              options.aperture, choice.retarget.get());
      r.states_s.push_back(since(t_states) / kRepeats);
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
        renderer->Render(rig->Pose(r.states.front(), options.scene, options.width,
                                   options.height));  // warm-up
        const auto t = SteadyClock::now();
        for (const FaceState& state : r.states) {
          Image image =
              renderer->Render(rig->Pose(state, options.scene, options.width, options.height));
          if (job.msaa == 0 && job.fxaa) render::Fxaa(image);
        }
        r.render_s.push_back(since(t));
      }
      // The render job as puppet runs it: render thread, encode thread, audio mux.
      job.fps = fps;
      job.source = clip;
      job.audio = clip;
      const std::filesystem::path out = scratch / "bench-puppet.mp4";
      r.job_s.push_back(RenderAvatarVideo(track, out, job).seconds);
      std::error_code ignored;
      std::filesystem::remove(out, ignored);
    }
  }
  for (std::size_t a = 0; a < avatars.size(); ++a) {
    Runs& r = runs[a];
    AvatarBench row;
    row.avatar = avatars[a].avatar.name;
    row.states_over_track = Median(r.states_s) / track_seconds;
    row.render_fps = bench.frames / Median(r.render_s);
    const double job_seconds = Median(r.job_s);
    row.job_fps = bench.frames / job_seconds;
    row.puppet_fps = bench.frames / (track_seconds + job_seconds);
    bench.avatars.push_back(row);
  }
  return bench;
}

}  // namespace avp::puppet

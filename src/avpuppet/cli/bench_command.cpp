// avpuppet bench track: frames per second of decode, dlib's documented use and avpuppet's
// tracker on the same clips in one process, with their ratios and the landmark agreement.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "avpuppet/batch/batch_job.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/eval/params_bench.h"
#include "avpuppet/eval/track_bench.h"
#include "avpuppet/experiment/server_bench.h"
#include "avpuppet/live/live_bench.h"
#include "avpuppet/puppet/puppet_bench.h"

namespace avp::cli {
namespace {

struct BenchFlags {
  std::vector<std::string> clips;
  int repeats = 3;
  std::string avatar;      // bench puppet: beside the built-in head
  int participants = 200;  // bench experiment
  int workers = 256;
  int think_ms = 1500;
  int arrival_ms = 5000;
  std::string batch_steps = "track,params,puppet";  // bench batch
  double seconds = 60.0;                            // bench live
  int batch_jobs = 2;
  TrackingFlags tracking;
};

int RunBench(const BenchFlags& f) {
  eval::BenchOptions o;
  o.tracking = f.tracking.ToOptions();
  o.repeats = f.repeats;
  std::printf("%-24s %6s %9s %8s %8s %10s %12s %9s %9s %12s %11s\n", "clip", "frames", "decode/s",
              "dlib/s", "track/s", "track/dlib", "decode/track", "mean_diff", "max_diff",
              "track_jitter", "dlib_jitter");
  double frames = 0, decode_s = 0, dlib_s = 0, track_s = 0, diff_sum = 0;
  double track_jitter_sum = 0, dlib_jitter_sum = 0;
  double track_startup_s = 0, dlib_startup_s = 0;
  int compared = 0;
  for (const std::string& clip : f.clips) {
    const eval::ClipBench b = eval::BenchTrack(clip, o);
    std::printf("%-24s %6d %9.0f %8.1f %8.0f %9.1fx %11.2fx %9.4f %9.4f %12.4f %11.4f\n",
                b.clip.filename().string().c_str(), b.frames, b.decode_fps, b.dlib_fps, b.track_fps,
                b.track_fps / b.dlib_fps, b.decode_fps / b.track_fps,
                b.agreement.mean_normalised_difference, b.agreement.max_normalised_difference,
                b.track_jitter, b.dlib_jitter);
    track_jitter_sum += b.track_jitter * b.frames;
    dlib_jitter_sum += b.dlib_jitter * b.frames;
    frames += b.frames;
    decode_s += b.frames / b.decode_fps;
    dlib_s += b.frames / b.dlib_fps;
    track_s += b.frames / b.track_fps;
    diff_sum += b.agreement.mean_normalised_difference * b.agreement.frames_compared;
    compared += b.agreement.frames_compared;
    track_startup_s = std::max(track_startup_s, b.track_startup_s);
    dlib_startup_s = std::max(dlib_startup_s, b.dlib_startup_s);
  }
  if (f.clips.size() > 1) {
    std::printf("%-24s %6.0f %9.0f %8.1f %8.0f %9.1fx %11.2fx %9.4f %9s %12.4f %11.4f\n", "all",
                frames, frames / decode_s, frames / dlib_s, frames / track_s, dlib_s / track_s,
                track_s / decode_s, compared ? diff_sum / compared : 0.0, "",
                track_jitter_sum / frames, dlib_jitter_sum / frames);
  }
  // A command loads its models once, then tracks: what a user waits for.
  const double ours = track_startup_s + track_s, theirs = dlib_startup_s + dlib_s;
  std::printf(
      "start-up (models loaded): track %.3f s, dlib %.3f s; whole job (start-up + %.0f "
      "frames): track %.2f s, dlib %.2f s, %.1fx\n",
      track_startup_s, dlib_startup_s, frames, ours, theirs, theirs / ours);
  return 0;
}

int RunBenchParams(const BenchFlags& f) {
  std::vector<std::filesystem::path> clips(f.clips.begin(), f.clips.end());
  const eval::ParamsBench b = eval::BenchParams(clips, f.tracking.ToOptions(), f.repeats);
  std::printf("%d frames with a face\n", b.frames);
  std::printf("  track (baseline)   %10.0f frames/s\n", b.track_fps);
  std::printf("  train model        %10.3f s  (%.0f frames/s)\n", b.train_seconds,
              b.frames / b.train_seconds);
  std::printf("  fit parameters     %10.0f frames/s  = %.1fx tracking, %.2f %% of its time\n",
              b.fit_fps, b.fit_fps / b.track_fps, 100.0 * b.track_fps / b.fit_fps);
  std::printf("  appearance features%10.0f frames/s  = %.1fx tracking, %.1f %% of its time\n",
              b.features_fps, b.features_fps / b.track_fps, 100.0 * b.track_fps / b.features_fps);
  std::printf("  eye DCT block      %10.0f /s partial, %.0f /s cv::dct + cut = %.2fx\n",
              b.partial_dct_per_s, b.opencv_dct_per_s, b.partial_dct_per_s / b.opencv_dct_per_s);
  return 0;
}

int RunBenchPuppet(const BenchFlags& f) {
  // The built-in head and the default (or given) glTF avatar, on the same track.
  std::vector<puppet::BenchAvatar> avatars = {{}};
  puppet::AvatarChoice other = puppet::ChooseAvatar(f.avatar);
  if (!other.notice.empty()) std::fprintf(stderr, "avpuppet: notice: %s\n", other.notice.c_str());
  if (!other.builtin()) {
    // And the same face unpainted (face_paint.h), for what the painted lips and brows cost.
    avatar::GltfAvatarOptions unpainted;
    unpainted.paint_face = false;
    puppet::AvatarChoice plain = puppet::ChooseAvatar(f.avatar, unpainted);
    plain.name += " plain";
    // And with 4x multisampling instead of FXAA (the job's default before).
    puppet::AvatarChoice multisampled = other;
    multisampled.name += " 4x MSAA";
    avatars.push_back({std::move(other)});
    avatars.push_back({std::move(plain)});
    avatars.push_back({std::move(multisampled), 4});
  }
  std::printf("%-24s %6s %9s %9s %8s  %-20s %9s %9s %10s %8s %12s\n", "clip", "frames", "size",
              "decode/s", "track/s", "avatar", "render/s", "job/s", "puppet/s", "x real",
              "states/track");
  const auto scratch = std::filesystem::temp_directory_path();
  std::string backend;
  for (const std::string& clip : f.clips) {
    const puppet::PuppetBench b = puppet::BenchPuppet(
        clip, f.tracking.ToOptions(), puppet::RenderJobOptions{}, avatars, scratch, f.repeats);
    const std::string size = std::to_string(b.width) + "x" + std::to_string(b.height);
    for (std::size_t i = 0; i < b.avatars.size(); ++i) {
      const puppet::AvatarBench& a = b.avatars[i];
      if (i == 0)
        std::printf("%-24s %6d %9s %9.0f %8.0f", std::filesystem::path(clip).filename().c_str(),
                    b.frames, size.c_str(), b.decode_fps, b.track_fps);
      else
        std::printf("%-24s %6s %9s %9s %8s", "", "", "", "", "");
      std::printf("  %-20s %9.1f %9.1f %10.1f %8.2f %11.2f%%\n", a.avatar.c_str(), a.render_fps,
                  a.job_fps, a.puppet_fps, a.puppet_fps / b.fps, 100 * a.states_over_track);
    }
    backend = b.backend;
  }
  std::printf(
      "(avatar 720x576, %s, FXAA unless 4x MSAA is named; puppet/s = frames / (track + render "
      "job); x real = puppet/s over the "
      "clip's frame rate; states/track = the face states' time (with the avatar's landmark "
      "retargeting) over the tracking's; medians of %d rounds)\n",
      backend.c_str(), f.repeats);
  return 0;
}

// bench batch: the same batch with --jobs 1, then --jobs N, each into a scratch folder: the
// speed-up, and per step CPU seconds per hour of video and peak memory per worker.
int RunBenchBatch(const BenchFlags& f) {
  const batch::Manifest manifest = batch::ReadManifest(f.clips.at(0));
  const std::filesystem::path scratch = std::filesystem::temp_directory_path() /
                                        ("avpuppet-bench-batch-" + std::to_string(::getpid()));
  batch::BatchOptions o;
  o.plan.steps = batch::ParseSteps(f.batch_steps);
  std::error_code ec;
  o.binary = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the avpuppet binary (/proc/self/exe)");
  std::vector<std::pair<int, batch::BatchSummary>> runs;
  try {
    for (const int jobs : {1, f.batch_jobs}) {
      o.jobs = jobs;
      o.plan.out = scratch / ("jobs" + std::to_string(jobs));
      runs.emplace_back(jobs, batch::RunBatch(manifest, o));
      std::filesystem::remove_all(o.plan.out);
      if (runs.back().second.failed > 0)
        throw std::runtime_error("bench batch: " + runs.back().second.failures.front().id + ": " +
                                 runs.back().second.failures.front().error);
    }
  } catch (...) {
    std::filesystem::remove_all(scratch);
    throw;
  }
  std::filesystem::remove_all(scratch);
  const batch::BatchSummary& one = runs.front().second;
  std::printf("%s: %d recordings, %.1f s of video, steps %s, %d items\n", f.clips[0].c_str(),
              one.recordings, one.video_hours * 3600, f.batch_steps.c_str(), one.items);
  std::printf("%6s %9s %12s %10s\n", "jobs", "wall s", "x real time", "speed-up");
  for (const auto& [jobs, s] : runs)
    std::printf("%6d %9.1f %12.2f %10.2f\n", jobs, s.seconds, one.video_hours * 3600 / s.seconds,
                one.seconds / s.seconds);
  std::printf("%-8s %14s %14s %18s\n", "step", "CPU s / hour", "wall s / item", "peak MB / worker");
  for (const batch::StepSummary& step : runs.back().second.steps)
    std::printf("%-8s %14.0f %14.2f %18.0f\n", step.step.c_str(), step.CpuSecondsPerVideoHour(),
                step.done > 0 ? step.wall_seconds / step.done : 0.0, step.max_rss_kb / 1024.0);
  std::printf("(per step: the --jobs %d run's; CPU of each item's process and what it ran)\n",
              f.batch_jobs);
  return 0;
}

// bench live: the built-in head (the baseline) and the avatar asked for, each a minute of the
// looped clip in real time into a window and to VMC.
int RunBenchLive(const BenchFlags& f) {
  live::LiveBenchOptions options;
  options.clip = f.clips.at(0);
  options.seconds = f.seconds;
  options.tracking = f.tracking.ToOptions();
  options.avatars.push_back(puppet::ChooseAvatar("builtin"));
  puppet::AvatarChoice other = puppet::ChooseAvatar(f.avatar);
  if (!other.notice.empty()) std::fprintf(stderr, "avpuppet: notice: %s\n", other.notice.c_str());
  if (!other.builtin()) options.avatars.push_back(std::move(other));
  options.scratch = std::filesystem::temp_directory_path() /
                    ("avpuppet-bench-live-" + std::to_string(::getpid()));
  std::vector<live::LiveBenchRow> rows;
  try {
    rows = live::BenchLive(options);
  } catch (...) {
    std::filesystem::remove_all(options.scratch);
    throw;
  }
  std::filesystem::remove_all(options.scratch);
  std::printf(
      "%s looped to %.0f s, %dx%d at 25 fps, in real time; the avatar in a %dx%d window "
      "(%s), VMC to a local port; ms from capture:\n",
      std::filesystem::path(options.clip).filename().c_str(), options.seconds, options.width,
      options.height, options.width, options.height,
      rows.empty() ? "" : rows.front().backend.c_str());
  std::printf("%-16s %7s %8s %7s %7s %15s %15s %17s %15s %12s\n", "avatar", "frames", "dropped",
              "drawn", "sent", "state p50/p95", "OSC p50/p95", "shown p50/p95", "shown/baseline",
              "RSS MB 5s/end");
  for (const live::LiveBenchRow& r : rows) {
    std::printf(
        "%-16s %7lld %8lld %7lld %7lld %7.1f/%-7.1f %7.1f/%-7.1f %8.1f/%-8.1f %15.2f "
        "%5.0f/%-5.0f\n",
        r.avatar.c_str(), r.frames, r.dropped, r.drawn, r.processed, r.state_p50, r.state_p95,
        r.sent_p50, r.sent_p95, r.shown_p50, r.shown_p95, r.shown_p50 / rows.front().shown_p50,
        r.rss_start_mb, r.rss_end_mb);
  }
  std::printf(
      "(targets, issue 17: OSC p50 < 15 ms, shown p50 < 40 ms and p95 < 60 ms, no "
      "dropped frames, memory flat)\n");
  return 0;
}

int RunBenchExperiment(const BenchFlags& f) {
  const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() / ("avpuppet-bench-" + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  experiment::ServerBenchOptions options;
  options.participants = {1, f.participants};
  options.workers = f.workers;
  options.think_ms = f.think_ms;
  options.arrival_ms = f.arrival_ms;
  options.scratch = scratch;
  std::vector<experiment::ServerBenchRow> rows;
  try {
    rows = experiment::BenchExperimentServer(options);
  } catch (...) {
    std::filesystem::remove_all(scratch);
    throw;
  }
  std::filesystem::remove_all(scratch);
  std::printf(
      "each participant on one kept-alive connection, registering within the first %d ms; per "
      "trial the stimulus (%zu kB), about %d ms to watch and choose, the answer; %d workers; "
      "latencies of the sessions' requests, the registrations' apart:\n",
      options.arrival_ms, options.stimulus_bytes / 1000, options.think_ms, options.workers);
  std::printf("%12s %9s %9s %9s %9s %10s %9s %8s %13s %18s\n", "participants", "p50 ms", "p95 ms",
              "p99 ms", "max ms", "answers/s", "requests", "failed", "p95 / alone",
              "register p95/max");
  for (const experiment::ServerBenchRow& r : rows) {
    std::printf("%12d %9.1f %9.1f %9.1f %9.1f %10.0f %9lld %8d %13.2f %9.0f/%.0f ms\n",
                r.participants, r.p50_ms, r.p95_ms, r.p99_ms, r.max_ms, r.answers_per_s, r.requests,
                r.failed_participants, r.p95_ms / rows.front().p95_ms, r.registration_p95_ms,
                r.registration_max_ms);
    if (!r.first_error.empty()) std::printf("  first failure: %s\n", r.first_error.c_str());
  }
  return 0;
}

}  // namespace

Command RegisterBench(CLI::App& app) {
  auto f = std::make_shared<BenchFlags>();
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks against baselines in one process");
  bench->require_subcommand(1);
  CLI::App* c = bench->add_subcommand(
      "track", "Decode-only vs dlib detect-every-frame vs avpuppet track, with ratios");
  c->add_option("clips", f->clips, "Video clips")->required()->check(CLI::ExistingFile);
  c->add_option("--repeats", f->repeats, "Runs of decode and track; the fastest counts")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  f->tracking.Add(*c);
  CLI::App* p = bench->add_subcommand(
      "params", "Articulatory model training and per-frame fitting against tracking, one process");
  p->add_option("clips", f->clips, "Video clips of one speaker")
      ->required()
      ->check(CLI::ExistingFile);
  p->add_option("--repeats", f->repeats, "Runs of the fits; the fastest counts")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  f->tracking.Add(*p);
  CLI::App* pp = bench->add_subcommand(
      "puppet", "The whole puppet job against decode-only, tracking and render-only, one process");
  pp->add_option("clips", f->clips, "Video clips")->required()->check(CLI::ExistingFile);
  pp->add_option("--avatar", f->avatar,
                 "glTF / VRM avatar to run beside the built-in head (default: the ICT face)");
  pp->add_option("--repeats", f->repeats,
                 "Rounds of every avatar's runs (tracking too); each figure is their median")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  f->tracking.Add(*pp);
  CLI::App* e = bench->add_subcommand(
      "experiment",
      "The experiment server under a class at once: request latency against one participant "
      "alone, one process");
  e->add_option("--participants", f->participants, "Participants at once")
      ->capture_default_str()
      ->check(CLI::Range(1, 2000));
  e->add_option("--workers", f->workers, "The server's worker threads (experiment serve --workers)")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  e->add_option("--think", f->think_ms,
                "Milliseconds each participant takes per trial (drawn from half to 1.5 times)")
      ->capture_default_str()
      ->check(CLI::Range(0, 60000));
  e->add_option("--arrival", f->arrival_ms,
                "Milliseconds over which the class registers (0: all at once, then all start "
                "together)")
      ->capture_default_str()
      ->check(CLI::Range(0, 600000));
  CLI::App* bb = bench->add_subcommand(
      "batch",
      "avpuppet batch on a manifest with --jobs 1 and --jobs N, one call: the speed-up, "
      "CPU seconds per hour of video and memory per worker, per step");
  bb->add_option("manifest", f->clips, "A batch manifest (see avpuppet batch --help)")
      ->required()
      ->expected(1)
      ->check(CLI::ExistingFile);
  bb->add_option("--steps", f->batch_steps, "The batch's steps")->capture_default_str();
  bb->add_option("--jobs", f->batch_jobs, "The worker processes of the second run")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  CLI::App* lv = bench->add_subcommand(
      "live",
      "avpuppet live in real time into a window and to VMC, a clip looped to a minute at "
      "640x480: latency from capture to face state, OSC sent and frame shown, drops, memory; "
      "the built-in head as the baseline beside the avatar (needs a display: xvfb-run)");
  lv->add_option("clip", f->clips, "A video clip of one speaker (looped)")
      ->required()
      ->expected(1)
      ->check(CLI::ExistingFile);
  lv->add_option("--avatar", f->avatar,
                 "glTF / VRM avatar to run beside the built-in head (default: the ICT face)");
  lv->add_option("--seconds", f->seconds, "How long the looped input runs")
      ->capture_default_str()
      ->check(CLI::Range(5.0, 3600.0));
  f->tracking.Add(*lv);
  return [f, p, pp, e, bb, lv] {
    if (lv->parsed()) return RunBenchLive(*f);
    if (bb->parsed()) return RunBenchBatch(*f);
    if (e->parsed()) return RunBenchExperiment(*f);
    if (pp->parsed()) return RunBenchPuppet(*f);
    return p->parsed() ? RunBenchParams(*f) : RunBench(*f);
  };
}

}  // namespace avp::cli

// avpuppet track: video/webcam/images -> landmarks.csv (+ an overlay video to check by eye).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/interrupt.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/io/landmark_csv.h"
#include "avpuppet/io/table_sidecar.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/tracking/track_video.h"
#include "avpuppet/video/video_writer.h"

namespace avp::cli {
namespace {

namespace fs = std::filesystem;

struct TrackFlags {
  std::vector<std::string> inputs;
  std::optional<int> camera;
  std::string output;
  std::string overlay;
  double fps = 0.0;
  double folder_fps = 25.0;
  int max_frames = 0;
  bool quiet = false;
  TrackingFlags tracking;
};

struct Job {
  video::SourceOptions source;
  std::string name;  // for messages
  fs::path csv;
  fs::path overlay;  // empty: none
};

// Tracks one input; throws with a one-line message on failure, writing nothing.
void RunJob(const Job& job, const TrackFlags& f, tracking::FaceTracker& tracker,
            const Interrupt& interrupt) {
  std::unique_ptr<video::VideoSource> source = tracking::OpenSource(job.source, true);
  const video::StreamInfo info = source->Info();
  CreateParent(job.csv);
  CreateParent(job.overlay);
  io::LandmarkCsvWriter csv(job.csv);
  std::unique_ptr<video::VideoWriter> overlay;
  if (!job.overlay.empty())
    overlay = std::make_unique<video::VideoWriter>(job.overlay, info.width, info.height,
                                                   info.output_fps > 0 ? info.output_fps : 25.0);
  Progress progress("track " + job.name, f.quiet);
  const int total = f.max_frames > 0                 ? f.max_frames
                    : info.frame_count && f.fps == 0 ? *info.frame_count
                                                     : -1;
  int found = 0;
  const tracking::TrackVideoResult result =
      tracking::TrackSource(*source, tracker, [&](const Frame& frame, const TrackRecord& record) {
        csv.Write(record);
        if (overlay) overlay->Write(video::DrawTrackOverlay(frame.image, record));
        found += record.success;
        progress.Update(frame.index + 1, total);
        if (f.max_frames > 0 && frame.index + 1 >= f.max_frames) return false;
        return !interrupt.interrupted();
      });
  progress.Finish();

  const int frames = static_cast<int>(result.records.size());
  if (frames == 0) throw std::runtime_error("no frames could be read from " + job.name);
  if (found == 0)
    throw std::runtime_error("no face found in any of the " + std::to_string(frames) +
                             " frames of " + job.name);
  csv.Commit(pipeline::TrackMetadataFor(job.name, info, result.records));
  if (overlay) overlay->Commit();
  if (!f.quiet) {
    const tracking::TrackerStats& s = result.stats;
    std::fprintf(stderr,
                 "%s: %s, %d frames at %.2f fps; face on %d (%.1f%%); %d detections, %d losses; "
                 "%.0f frames/s; wrote %s%s%s\n",
                 job.name.c_str(), info.description.c_str(), frames, info.output_fps, found,
                 100.0 * found / frames, s.detections, s.losses, frames / result.seconds,
                 job.csv.c_str(), overlay ? " and " : "", overlay ? job.overlay.c_str() : "");
  }
}

std::vector<Job> PlanJobs(const TrackFlags& f) {
  if (!f.overlay.empty() && (f.camera || f.inputs.size() == 1)) CheckVideoOutput(f.overlay);
  video::SourceOptions base;
  base.resample_fps = f.fps;
  base.folder_fps = f.folder_fps;
  std::vector<Job> jobs;
  if (f.camera) {
    Job job{base, "camera " + std::to_string(*f.camera), f.output, f.overlay};
    job.source.kind = video::SourceOptions::Kind::kCamera;
    job.source.camera_index = *f.camera;
    jobs.push_back(job);
  } else if (f.inputs.size() == 1) {
    Job job{base, f.inputs[0], f.output, f.overlay};
    job.source.path = f.inputs[0];
    jobs.push_back(job);
  } else {
    // Several inputs: -o and --overlay name folders, one <stem>.csv / <stem>.mp4 per input.
    if (fs::exists(f.output) && !fs::is_directory(f.output))
      throw std::invalid_argument("with several inputs, -o names a folder; " + f.output +
                                  " is a file");
    std::set<std::string> stems;
    for (const std::string& input : f.inputs) {
      const std::string stem = fs::path(input).stem().string();
      if (!stems.insert(stem).second)
        throw std::invalid_argument("two inputs would both write " + stem + ".csv: " + input);
      Job job{base, input, fs::path(f.output) / (stem + ".csv"),
              f.overlay.empty() ? fs::path() : fs::path(f.overlay) / (stem + ".mp4")};
      job.source.path = input;
      jobs.push_back(job);
    }
  }
  for (const Job& job : jobs)
    if (std::string error = job.source.Check(); !error.empty()) throw std::invalid_argument(error);
  return jobs;
}

int RunTrack(const TrackFlags& f) {
  const std::vector<Job> jobs = PlanJobs(f);
  // Models load once (about a second for the ERT model) for all inputs.
  std::unique_ptr<tracking::FaceTracker> tracker =
      tracking::CreateFaceTracker(f.tracking.ToOptions());
  const Interrupt interrupt;
  int failed = 0;
  std::string first_error;
  for (const Job& job : jobs) {
    if (interrupt.interrupted()) break;
    try {
      RunJob(job, f, *tracker, interrupt);
    } catch (const std::exception& e) {
      if (jobs.size() == 1) throw;
      // In a batch, one bad input is reported and the others still run.
      std::fprintf(stderr, "avpuppet: error: %s\n", e.what());
      ++failed;
    }
  }
  if (failed > 0)
    throw std::runtime_error(std::to_string(failed) + " of " + std::to_string(jobs.size()) +
                             " inputs failed");
  return 0;
}

}  // namespace

Command RegisterTrack(CLI::App& app) {
  auto flags = std::make_shared<TrackFlags>();
  CLI::App* c = app.add_subcommand(
      "track", "Track 68 facial landmarks through a video, webcam or image folder");
  auto* input = c->add_option("inputs", flags->inputs,
                              "Video files (anything FFmpeg reads) or folders of images");
  auto* camera = c->add_option("--camera", flags->camera, "Webcam index N (/dev/videoN)");
  input->excludes(camera);
  c->add_option("-o,--output", flags->output,
                "Landmark CSV to write (OpenFace column names); with several inputs, a folder "
                "for one <name>.csv each")
      ->required();
  c->add_option("--overlay", flags->overlay,
                "Also write an MP4 with the landmarks drawn on it (several inputs: a folder)");
  c->add_option("--fps", flags->fps,
                "Resample to this frame rate (the paper: 25); 0 keeps the "
                "source's")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--folder-fps", flags->folder_fps, "Frame rate given to an image folder")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->add_option("--max-frames", flags->max_frames, "Stop after N frames (0: all; webcam: Ctrl-C)")
      ->check(CLI::NonNegativeNumber);
  c->add_flag("-q,--quiet", flags->quiet, "No progress or summary on stderr");
  flags->tracking.Add(*c);
  c->footer("\nThe CSV's columns (OpenFace's names), one row per frame, [unit]:\n" +
            io::DescribeColumns(io::LandmarkCsvColumns()) +
            "Beside it, its sidecar OUTPUT.json (clip.csv -> clip.csv.json): the video's frame "
            "size [px] and frame\nrate [frames/s], the camera 'params' computes the head pose "
            "with (pinhole: focal length and\nprincipal point [px]) and every column's unit. "
            "docs/formats.md describes both files.");
  c->callback([input, camera]() {
    if (input->count() == 0 && camera->count() == 0)
      throw CLI::RequiredError("track needs an INPUT or --camera N");
  });
  return [flags] { return RunTrack(*flags); };
}

}  // namespace avp::cli

// avpuppet track: video/webcam/images -> landmarks.csv (+ an overlay video to check by eye).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/io/landmark_csv.h"
#include "avpuppet/tracking/track_video.h"
#include "avpuppet/video/video_writer.h"

namespace avp::cli {
namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void OnInterrupt(int) { g_interrupted = true; }

struct TrackFlags {
  std::string input;
  std::optional<int> camera;
  std::string output;
  std::string overlay;
  double fps = 0.0;
  double folder_fps = 25.0;
  int max_frames = 0;
  bool quiet = false;
  TrackingFlags tracking;
};

int RunTrack(const TrackFlags& f) {
  tracking::TrackVideoOptions o;
  if (f.camera) {
    o.source.kind = video::SourceOptions::Kind::kCamera;
    o.source.camera_index = *f.camera;
  } else {
    o.source.path = f.input;
  }
  o.source.resample_fps = f.fps;
  o.source.folder_fps = f.folder_fps;
  if (std::string error = o.source.Check(); !error.empty()) throw std::invalid_argument(error);
  o.tracking = f.tracking.ToOptions();

  for (const std::string& out : {f.output, f.overlay}) {
    const std::filesystem::path parent = std::filesystem::path(out).parent_path();
    if (!out.empty() && !parent.empty()) std::filesystem::create_directories(parent);
  }
  const std::string input_name = f.camera ? "camera " + std::to_string(*f.camera) : f.input;
  io::LandmarkCsvWriter csv(f.output);
  std::unique_ptr<video::VideoWriter> overlay;
  Progress progress("track " + input_name, f.quiet);

  std::signal(SIGINT, OnInterrupt);
  int found = 0;
  const tracking::TrackVideoResult result =
      tracking::TrackVideo(o, [&](const Frame& frame, const TrackRecord& record) {
        if (!overlay && !f.overlay.empty())
          overlay = std::make_unique<video::VideoWriter>(
              f.overlay, frame.image.width(), frame.image.height(), f.fps > 0 ? f.fps : 25.0);
        csv.Write(record);
        if (overlay) overlay->Write(video::DrawTrackOverlay(frame.image, record));
        found += record.success;
        progress.Update(frame.index + 1, -1);
        if (f.max_frames > 0 && frame.index + 1 >= f.max_frames) return false;
        return !g_interrupted.load();
      });
  std::signal(SIGINT, SIG_DFL);
  progress.Finish();

  const int frames = static_cast<int>(result.records.size());
  if (frames == 0) throw std::runtime_error("no frames could be read from " + input_name);
  if (found == 0)
    throw std::runtime_error("no face found in any of the " + std::to_string(frames) +
                             " frames of " + input_name);
  csv.Commit();
  if (overlay) overlay->Commit();
  if (!f.quiet) {
    const tracking::TrackerStats& s = result.stats;
    std::fprintf(stderr,
                 "%s: %s, %d frames at %.2f fps; face on %d (%.1f%%); %d detections, %d losses; "
                 "%.0f frames/s\nwrote %s%s%s\n",
                 input_name.c_str(), result.stream.description.c_str(), frames,
                 result.stream.output_fps, found, 100.0 * found / frames, s.detections, s.losses,
                 frames / result.seconds, f.output.c_str(), overlay ? " and " : "",
                 overlay ? f.overlay.c_str() : "");
  }
  return 0;
}

}  // namespace

Command RegisterTrack(CLI::App& app) {
  auto flags = std::make_shared<TrackFlags>();
  CLI::App* c = app.add_subcommand(
      "track", "Track 68 facial landmarks through a video, webcam or image folder");
  auto* input = c->add_option("input", flags->input,
                              "Video file (anything FFmpeg reads) or folder of images");
  auto* camera = c->add_option("--camera", flags->camera, "Webcam index N (/dev/videoN)");
  input->excludes(camera);
  c->add_option("-o,--output", flags->output, "Landmark CSV to write (OpenFace column names)")
      ->required();
  c->add_option("--overlay", flags->overlay, "Also write an MP4 with the landmarks drawn on it");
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
  c->callback([input, camera]() {
    if (input->count() == 0 && camera->count() == 0)
      throw CLI::RequiredError("track needs an INPUT or --camera N");
  });
  return [flags] { return RunTrack(*flags); };
}

}  // namespace avp::cli

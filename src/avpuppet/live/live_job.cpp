#include "avpuppet/live/live_job.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "avpuppet/core/statistics.h"
#include "avpuppet/io/arkit_files.h"
#include "avpuppet/live/latest_frame_source.h"
#include "avpuppet/live/online_model.h"
#include "avpuppet/live/realtime_source.h"
#include "avpuppet/pipeline/params_pipeline.h"

namespace avp::live {
namespace {

using Clock = LiveSource::Clock;

double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Resident memory, MB (/proc/self/statm); 0 where it cannot be read.
double ResidentMb() {
  std::ifstream statm("/proc/self/statm");
  long long pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0.0;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1e6;
}

std::unique_ptr<pipeline::ParamsStream> OpenStream(const LiveOptions& options,
                                                   const std::string& name,
                                                   const pipeline::ParamsOptions& params,
                                                   tracking::FaceTracker& tracker,
                                                   LiveSource** paced) {
  if (options.camera) {
    video::SourceOptions camera;
    camera.kind = video::SourceOptions::Kind::kCamera;
    camera.camera_index = *options.camera;
    return std::make_unique<pipeline::ParamsStream>(
        camera, name, params, tracker, [paced](std::unique_ptr<video::VideoSource> source) {
          auto latest = std::make_unique<LatestFrameSource>(std::move(source));
          *paced = latest.get();
          return std::unique_ptr<video::VideoSource>(std::move(latest));
        });
  }
  video::SourceOptions file;
  file.path = options.input;
  return std::make_unique<pipeline::ParamsStream>(
      file, name, params, tracker, [&options, paced](std::unique_ptr<video::VideoSource> source) {
        if (!options.realtime) return source;
        auto wrapped = std::make_unique<RealtimeSource>(std::move(source));
        *paced = wrapped.get();
        return std::unique_ptr<video::VideoSource>(std::move(wrapped));
      });
}

}  // namespace

LiveResult RunLive(const LiveOptions& options, tracking::FaceTracker& tracker) {
  if (options.camera.has_value() == !options.input.empty())
    throw std::invalid_argument("live takes one input: a camera or a video file");
  if (options.model && !options.save_model.empty())
    throw std::invalid_argument(
        "--save-model saves the model learnt as frames arrive: not with --model");
  const auto start = Clock::now();
  pipeline::ParamsOptions params;
  params.model = options.model;
  const std::string name =
      options.camera ? "camera " + std::to_string(*options.camera) : options.input;
  LiveSource* paced = nullptr;
  std::unique_ptr<pipeline::ParamsStream> stream =
      OpenStream(options, name, params, tracker, &paced);
  LiveResult result;
  const video::StreamInfo& info = stream->Info();
  result.fps = info.output_fps > 0 ? info.output_fps : 25.0;

  std::optional<OnlineModel> online;
  std::shared_ptr<const articulatory::ArticulatoryModel> online_model;
  if (!options.model) online.emplace("live", options.prior);

  std::optional<VmcSender> vmc;
  if (options.vmc) vmc.emplace(*options.vmc);
  std::optional<PlainOscSender> osc;
  if (options.osc) osc.emplace(*options.osc);
  std::optional<io::LiveLinkFaceCsvWriter> csv;
  if (!options.csv.empty()) csv.emplace(options.csv, result.fps);
  std::optional<LiveView> view;
  if (options.view.window || !options.view.record.empty()) {
    ViewOptions v = options.view;
    v.fps = result.fps;
    v.speaker_width = info.width;
    v.speaker_height = info.height;
    v.every_frame = !paced;  // a file as fast as it decodes: wait for the renderer, drop nothing
    if (!options.camera && v.audio.empty()) v.audio = options.input;
    view.emplace(v);
    result.window_error = view->window_error();
    if (!result.window_error.empty() && v.record.empty() && !options.vmc && !options.osc &&
        options.csv.empty())
      throw std::runtime_error(result.window_error + "; and there is no other output");
  }
  if (options.started) options.started(result.window_error);

  // Two minutes of faces for the closed-rest rule: the same bound as the online model's. An
  // avatar drawn here with landmarks (the ICT face) gets its landmark retargeting, as in
  // puppet, and every output the states it is posed with.
  const avatar::LandmarkRetarget* retarget = view ? options.view.avatar.retarget.get() : nullptr;
  avatar::FaceStateStream faces(options.mapping, {},
                                options.model ? avatar::LipAperture::FromModel(*options.model)
                                              : avatar::LipAperture::Generic(),
                                retarget, OnlineModel::kMaxFaces);
  FaceLoss loss(options.face_loss);
  const long long rss_every = std::lround(5 * result.fps);
  const pipeline::StreamSummary summary =
      stream->Run([&](const Frame& frame, const articulatory::ParamsRecord& record) {
        const Clock::time_point captured = paced ? paced->CaptureTime(frame) : Clock::now();
        if (online) {
          if (record.has_landmarks) online->Add(record.landmarks);
          if (auto latest = online->Latest(); latest != online_model) {
            online_model = std::move(latest);
            stream->SetModel(online_model.get());
            faces.Restart(avatar::LipAperture::FromModel(*online_model));
          }
        }
        std::optional<FaceState> measured;
        if (record.success) measured = faces.Next(record);
        const double time_s = std::max(0.0, frame.timestamp_s);
        const FaceState state = loss.Next(time_s, measured);
        result.faces_lost += loss.lost();
        FrameTimes times;
        times.face_state_ms = MsSince(captured);
        if (vmc) vmc->Send(state, time_s);
        if (osc) osc->Send(state, time_s);
        if (csv) csv->Write(time_s, state);
        times.sent_ms = MsSince(captured);
        if (paced) result.times.push_back(times);
        if (view) {
          ViewFrame v;
          v.index = frame.index;
          v.state = state;
          if (options.view.side_by_side) v.speaker = frame.image;
          if (options.view.show_landmarks) {
            v.tracked.frame = frame.index;
            v.tracked.success = record.has_landmarks;
            v.tracked.confidence = record.confidence;
            v.tracked.landmarks = record.landmarks;
          }
          v.captured = captured;
          view->Post(std::move(v));
        }
        ++result.frames;
        if (result.frames % rss_every == 0) result.rss_mb.push_back(ResidentMb());
        const bool quit = view && view->QuitRequested();
        return !quit && !(options.cancelled && options.cancelled());
      });
  if (csv) csv->Commit();
  if (view) {
    ViewResult v = view->Finish(true);
    result.shown_ms = std::move(v.capture_to_shown_ms);
    result.view_skipped = v.skipped;
    result.backend = v.backend;
    result.recorded = v.recorded;
  }
  if (online) {
    result.calibrations = online->calibrations();
    if (!options.save_model.empty()) {
      result.model_saved = online->Save(options.save_model);
      if (!result.model_saved)
        throw std::runtime_error("--save-model: " + name +
                                 " showed too few faces to learn a model; nothing written");
    }
  }
  result.rss_mb.push_back(ResidentMb());
  result.faces = summary.faces;
  result.stopped = summary.stopped;
  result.dropped = paced ? paced->dropped() : 0;
  if (!result.times.empty()) {
    std::vector<double> sent;
    for (const FrameTimes& t : result.times) sent.push_back(t.sent_ms);
    result.median_latency_ms = Median(std::move(sent));
  }
  if (vmc) result.vmc_report = vmc->Report();
  if (osc) result.osc_report = osc->Report();
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return result;
}

}  // namespace avp::live

#include "avpuppet/live/live_job.h"

#include <chrono>
#include <memory>
#include <stdexcept>
#include <vector>

#include "avpuppet/core/statistics.h"
#include "avpuppet/io/arkit_files.h"
#include "avpuppet/live/realtime_source.h"
#include "avpuppet/pipeline/params_pipeline.h"

namespace avp::live {

LiveResult RunLive(const LiveOptions& options, tracking::FaceTracker& tracker) {
  if (!options.model)
    throw std::invalid_argument("live needs the speaker's model (--model SPEAKER.json)");
  const auto start = RealtimeSource::Clock::now();
  pipeline::ParamsOptions params;
  params.model = options.model;
  RealtimeSource* paced = nullptr;
  pipeline::ParamsStream stream(
      options.input, params, tracker, [&](std::unique_ptr<video::VideoSource> source) {
        if (!options.realtime) return source;
        auto wrapped = std::make_unique<RealtimeSource>(std::move(source));
        paced = wrapped.get();
        return std::unique_ptr<video::VideoSource>(std::move(wrapped));
      });
  LiveResult result;
  result.fps = stream.Info().output_fps;
  std::optional<VmcSender> vmc;
  if (options.vmc) vmc.emplace(*options.vmc);
  std::optional<PlainOscSender> osc;
  if (options.osc) osc.emplace(*options.osc);
  std::optional<io::LiveLinkFaceCsvWriter> csv;
  if (!options.csv.empty()) csv.emplace(options.csv, result.fps > 0 ? result.fps : 25.0);

  avatar::FaceStateStream faces(options.mapping, {},
                                avatar::LipAperture::FromModel(*options.model));
  std::vector<double> latencies_ms;
  const pipeline::StreamSummary summary =
      stream.Run([&](const Frame& frame, const articulatory::ParamsRecord& record) {
        const FaceState state = faces.Next(record);
        const double time_s = std::max(0.0, frame.timestamp_s);
        if (vmc) vmc->Send(state, time_s);
        if (osc) osc->Send(state, time_s);
        if (csv) csv->Write(time_s, state);
        if (paced) {
          const std::chrono::duration<double, std::milli> lag =
              RealtimeSource::Clock::now() - paced->DueTime(frame);
          latencies_ms.push_back(lag.count());
        }
        return !(options.cancelled && options.cancelled());
      });
  if (csv) csv->Commit();
  result.frames = summary.frames;
  result.faces = summary.faces;
  result.stopped = summary.stopped;
  result.dropped = paced ? paced->dropped() : 0;
  if (!latencies_ms.empty()) result.median_latency_ms = Median(std::move(latencies_ms));
  if (vmc) result.vmc_report = vmc->Report();
  if (osc) result.osc_report = osc->Report();
  result.seconds = std::chrono::duration<double>(RealtimeSource::Clock::now() - start).count();
  return result;
}

}  // namespace avp::live

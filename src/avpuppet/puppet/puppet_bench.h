// `avpuppet bench puppet`: frames per second of the whole job on a clip, next to decode-only,
// tracking, render-only and encode figures measured in the same process.
#pragma once

#include <filesystem>
#include <string>

#include "avpuppet/puppet/render_job.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::puppet {

struct PuppetBench {
  int frames = 0;
  int width = 0, height = 0;  // source
  double decode_fps = 0.0;    // decode only
  double track_fps = 0.0;     // decode + track + calibrate + fit
  double render_fps = 0.0;    // pose + render only, one thread
  double job_fps = 0.0;       // render + encode + mux (RenderAvatarVideo)
  double puppet_fps = 0.0;    // the whole job: frames / (track time + job time)
  std::string backend;
};

PuppetBench BenchPuppet(const std::filesystem::path& clip,
                        const tracking::TrackingOptions& tracking, const RenderJobOptions& options,
                        const std::filesystem::path& scratch);

}  // namespace avp::puppet

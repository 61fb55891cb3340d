// `avpuppet bench puppet`: frames per second of the whole job on a clip, next to decode-only,
// tracking, render-only and encode figures measured in the same process, for each avatar (the
// built-in head beside the ICT face, say) on the same track.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avpuppet/puppet/render_job.h"
#include "avpuppet/tracking/track_video.h"

namespace avp::puppet {

struct AvatarBench {
  std::string avatar;       // AvatarChoice::name
  double render_fps = 0.0;  // pose + render only, one thread
  // The face states of the whole track (FaceStatesForTrack: the mapping, with this avatar's
  // landmark retargeting where it has one) in seconds, over the tracking's: the retargeting's
  // cost beside the tracking that feeds it.
  double states_over_track = 0.0;
  double job_fps = 0.0;     // face states + render + encode + mux (RenderAvatarVideo)
  double puppet_fps = 0.0;  // the whole job: frames / (track time + job time)
};

struct PuppetBench {
  int frames = 0;
  int width = 0, height = 0;         // source
  double fps = 0.0;                  // the clip's frame rate (its timestamps): real time
  double decode_fps = 0.0;           // decode only
  double track_fps = 0.0;            // decode + track + calibrate + fit
  std::vector<AvatarBench> avatars;  // in the order asked
  std::string backend;
};

// One avatar as the bench draws it: the avatar and its antialiasing (RenderJobOptions::msaa).
struct BenchAvatar {
  AvatarChoice avatar;
  int msaa = 0;
};

// The clip is tracked `repeats` times; then, `repeats` rounds, each avatar of `avatars` in turn
// (`options.avatar` and `options.msaa` replaced by its own) renders the first track, alone and
// as the job. Every figure is the median of its runs.
PuppetBench BenchPuppet(const std::filesystem::path& clip,
                        const tracking::TrackingOptions& tracking, const RenderJobOptions& options,
                        const std::vector<BenchAvatar>& avatars,
                        const std::filesystem::path& scratch, int repeats = 1);

}  // namespace avp::puppet

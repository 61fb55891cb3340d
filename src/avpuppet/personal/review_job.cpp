#include "avpuppet/personal/review_job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "avpuppet/appearance/frame_selection.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/video/image_io.h"

namespace avp::personal {
namespace {

namespace fs = std::filesystem;

// The doubtful faces, worst first, no two of one video closer than min_gap frames.
std::vector<int> PickDoubtful(const SpeakerFrames& tracked, const ReviewJobOptions& options,
                              int count) {
  std::vector<int> doubtful;
  for (std::size_t k = 0; k < tracked.faces.size(); ++k)
    if (!tracked.faces[k].trusted) doubtful.push_back(int(k));
  const auto badness = [&](int k) {
    const SpeakerFrame& f = tracked.faces[std::size_t(k)];
    // Both tests on one scale: how far past its limit a frame is.
    const double confidence = options.speaker.min_confidence > 0
                                  ? 1.0 - f.confidence / options.speaker.min_confidence
                                  : 0.0;
    return std::max(confidence, f.residual_z / options.speaker.outlier_z - 1.0);
  };
  std::stable_sort(doubtful.begin(), doubtful.end(),
                   [&](int a, int b) { return badness(a) > badness(b); });
  std::vector<int> chosen;
  for (int k : doubtful) {
    if (int(chosen.size()) >= count) break;
    const SpeakerFrame& f = tracked.faces[std::size_t(k)];
    const bool near = std::any_of(chosen.begin(), chosen.end(), [&](int c) {
      const SpeakerFrame& g = tracked.faces[std::size_t(c)];
      return g.input == f.input && std::abs(g.frame - f.frame) < options.min_gap;
    });
    if (!near) chosen.push_back(k);
  }
  return chosen;
}

// A spread of the trusted faces: the frame nearest each codeword of the articulatory
// parameters and head rotation.
std::vector<int> PickCoverage(const SpeakerFrames& tracked, int count) {
  std::vector<int> owner;
  std::vector<std::vector<float>> features;
  for (std::size_t k = 0; k < tracked.faces.size(); ++k) {
    const SpeakerFrame& f = tracked.faces[k];
    if (!f.trusted) continue;
    std::vector<float> v;
    for (double p : f.fit.parameters) v.push_back(float(p));
    for (double r : f.fit.rotation) v.push_back(float(r));
    features.push_back(std::move(v));
    owner.push_back(int(k));
  }
  if (features.empty() || count <= 0) return {};
  appearance::SelectionOptions so;
  so.fraction = 0.0;
  so.min_count = std::min<int>(count, int(features.size()));
  std::vector<int> chosen;
  for (int index : appearance::SelectFrames(features, so))
    chosen.push_back(owner[std::size_t(index)]);
  return chosen;
}

}  // namespace

ReviewJobResult SelectFramesForReview(const std::vector<std::string>& videos,
                                      const fs::path& output, const ReviewJobOptions& options) {
  if (options.count < 1) throw std::invalid_argument("count must be at least 1");
  StagingFolder folder(output,
                       "a review's corrections are a person's work, so choose a new folder");
  SpeakerFramesOptions speaker = options.speaker;
  speaker.keep_crops = false;
  const SpeakerFrames tracked = TrackSpeaker(videos, speaker);
  ReviewJobResult result;
  result.frames = tracked.frames;
  result.faces = int(tracked.faces.size());
  result.trusted = tracked.trusted;
  result.doubtful = result.faces - result.trusted;

  const int doubtful_budget =
      int(std::lround(options.count * std::clamp(options.doubtful_share, 0.0, 1.0)));
  std::vector<int> chosen = PickDoubtful(tracked, options, doubtful_budget);
  const int doubtful_chosen = int(chosen.size());
  for (int k : PickCoverage(tracked, options.count - doubtful_chosen)) chosen.push_back(k);
  // In video order, as a person would step through them.
  std::sort(chosen.begin(), chosen.end());

  LandmarkReview& review = result.review;
  review.inputs = videos;
  std::map<std::pair<int, int>, std::size_t> wanted;  // (input, frame) -> item
  for (int k : chosen) {
    const SpeakerFrame& f = tracked.faces[std::size_t(k)];
    ReviewItem item;
    char id[32];
    std::snprintf(id, sizeof id, "frame-%03zu", review.items.size() + 1);
    item.id = id;
    item.input = videos[std::size_t(f.input)];
    item.frame = f.frame;
    item.timestamp_s = f.timestamp_s;
    item.image = "frames/" + item.id + ".png";
    item.reason = f.trusted                                       ? "coverage"
                  : f.confidence < options.speaker.min_confidence ? "low confidence"
                                                                  : "model residual";
    item.confidence = f.confidence;
    item.residual_z = f.residual_z;
    item.tracked = f.shape;  // image pixels until the crop is cut
    wanted[{f.input, f.frame}] = review.items.size();
    review.items.push_back(std::move(item));
  }

  // The crops need the pixels again: decode once more, without tracking.
  const fs::path& staging = folder.staging();
  fs::create_directories(staging / "frames");
  std::vector<bool> written(review.items.size(), false);
  for (std::size_t i = 0; i < videos.size(); ++i) {
    video::SourceOptions source;
    source.path = videos[i];
    source.resample_fps = options.speaker.resample_fps;
    auto stream = tracking::OpenSource(source, true);
    const std::string pass = InputPass("cutting frames from", videos[i], i, videos.size());
    const int total = video::ExpectedFrames(stream->Info());
    Frame frame;
    while (stream->Read(&frame)) {
      ReportPass(options.speaker.progress, pass, frame.index + 1, total);
      const auto it = wanted.find({int(i), frame.index});
      if (it == wanted.end()) continue;
      ReviewItem& item = review.items[it->second];
      const FaceCropResult crop = FaceCrop(frame.image, item.tracked);
      item.origin = crop.origin;
      for (Point2& p : item.tracked.points) p = p - crop.origin;
      video::SaveImage(staging / item.image, crop.crop);
      written[it->second] = true;
    }
  }
  for (std::size_t k = 0; k < written.size(); ++k)
    if (!written[k])
      throw std::runtime_error(review.items[k].input + ": frame " +
                               std::to_string(review.items[k].frame) +
                               " was not decoded again; the video does not decode the same way "
                               "twice");
  WriteLandmarkReview(staging, &review);
  folder.Commit();
  return result;
}

}  // namespace avp::personal

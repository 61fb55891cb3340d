#include "avpuppet/eval/tracker_comparison.h"

#include <chrono>
#include <stdexcept>

#include "avpuppet/core/geometry.h"
#include "avpuppet/io/grid_align.h"

namespace avp::eval {
namespace {

struct Run {
  std::vector<TrackRecord> records;
  double seconds = 0.0;
};

Run TrackClip(const std::filesystem::path& clip, tracking::FaceTracker& tracker,
              const std::string& pass, const PassProgress& progress) {
  video::SourceOptions source;
  source.path = clip;
  auto stream = tracking::OpenSource(source, true);
  const int total = video::ExpectedFrames(stream->Info());
  const auto start = std::chrono::steady_clock::now();
  Run run{tracking::TrackSource(*stream, tracker,
                                [&](const Frame& frame, const TrackRecord&) {
                                  ReportPass(progress, pass, frame.index + 1, total);
                                  return true;
                                })
              .records,
          0.0};
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

// Mean point movement between consecutive frames inside [0, until_s), over the eye distance.
double Jitter(const std::vector<TrackRecord>& r, double until_s, int* pairs) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 1; i < r.size(); ++i) {
    if (r[i].timestamp_s >= until_s) break;
    if (!r[i].success || !r[i - 1].success) continue;
    sum += NormalisedMeanError(r[i].landmarks, r[i - 1].landmarks);
    ++n;
  }
  *pairs = n;
  return sum;
}

}  // namespace

TrackerComparison CompareTrackers(const std::vector<std::filesystem::path>& clips,
                                  const tracking::TrackingOptions& a,
                                  const tracking::TrackingOptions& b,
                                  const PassProgress& progress) {
  auto tracker_a = tracking::CreateFaceTracker(a);
  auto tracker_b = tracking::CreateFaceTracker(b);
  TrackerComparison c;
  double agreement = 0.0, jitter_a = 0.0, jitter_b = 0.0;
  int still_b = 0;
  for (std::size_t k = 0; k < clips.size(); ++k) {
    const std::filesystem::path& clip = clips[k];
    std::filesystem::path align = clip;
    align.replace_extension(".align");
    if (!std::filesystem::exists(align))
      throw std::runtime_error(clip.string() + ": no " + align.filename().string() + " beside it");
    const std::vector<io::AlignedWord> words = io::ReadGridAlign(align);
    const double silence =
        !words.empty() && words.front().word == "sil" ? words.front().end_s : 0.0;
    const Run ra = TrackClip(clip, *tracker_a,
                             InputPass("the generic tracker on", clip, k, clips.size()), progress);
    const Run rb = TrackClip(clip, *tracker_b,
                             InputPass("the tracker tested on", clip, k, clips.size()), progress);
    c.seconds_a += ra.seconds;
    c.seconds_b += rb.seconds;
    for (std::size_t i = 0; i < std::min(ra.records.size(), rb.records.size()); ++i)
      if (ra.records[i].success && rb.records[i].success) {
        agreement += NormalisedMeanError(rb.records[i].landmarks, ra.records[i].landmarks);
        ++c.frames;
      }
    int pairs_a = 0, pairs_b = 0;
    jitter_a += Jitter(ra.records, silence, &pairs_a);
    jitter_b += Jitter(rb.records, silence, &pairs_b);
    c.still_frames += pairs_a;
    still_b += pairs_b;
    ++c.clips;
  }
  if (c.frames > 0) c.agreement = agreement / c.frames;
  if (c.still_frames > 0) c.jitter_a = jitter_a / c.still_frames;
  if (still_b > 0) c.jitter_b = jitter_b / still_b;
  return c;
}

}  // namespace avp::eval

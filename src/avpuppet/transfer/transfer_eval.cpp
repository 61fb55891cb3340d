#include "avpuppet/transfer/transfer_eval.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "avpuppet/core/statistics.h"
#include "avpuppet/eval/closure_eval.h"
#include "avpuppet/video/image_io.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::transfer {
namespace {

namespace fs = std::filesystem;

// Frames [first, last) of a word, clamped to the clip.
struct Window {
  long first = 0, last = 0;
};

Window WordWindow(const io::AlignedWord& w, eval::LabialClass kind, double fps, long frames) {
  // As eval/closure_eval.h: a bilabial word from one frame before its acoustic start (the silent
  // closure of a word-initial stop), other words one frame in from each end.
  const eval::SearchWindow t = eval::WordSearchWindow(w, kind, 1.0 / fps);
  Window out{std::lround(t.from_s * fps), std::lround(t.to_s * fps)};
  out.first = std::clamp(out.first, 0L, frames);
  out.last = std::clamp(out.last, out.first, frames);
  return out;
}

// The frame of the smallest opening in the window among frames with a face; -1 if none.
long MostClosed(const std::vector<FaceMeasures>& m, Window w) {
  long best = -1;
  for (long i = w.first; i < w.last; ++i)
    if (m[std::size_t(i)].face &&
        (best < 0 || m[std::size_t(i)].opening < m[std::size_t(best)].opening))
      best = i;
  return best;
}

// Whether the pixels show the face's lips shut in any frame of the window; nullopt where no
// frame of it has a face with its interior measured.
std::optional<bool> ShutByPixels(const std::vector<FaceMeasures>& m, Window w, double shut) {
  std::optional<bool> out;
  for (long i = w.first; i < w.last; ++i) {
    const FaceMeasures& f = m[std::size_t(i)];
    if (!f.face || !std::isfinite(f.interior)) continue;
    out = out.value_or(false) || f.interior <= shut;
  }
  return out;
}

// The face's opening at percentile p over the clip's frames with a face.
double OpeningPercentile(const std::vector<FaceMeasures>& m, double p) {
  std::vector<double> v;
  for (const FaceMeasures& f : m)
    if (f.face) v.push_back(f.opening);
  return v.empty() ? kNaN : Percentile(v, p);
}

// r at every lag of -max_lag..max_lag over the pairs that `pairs(lag)` gathers.
template <typename Gather>
MeasureScore ScoreLags(int max_lag, const Gather& pairs) {
  MeasureScore s;
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    std::vector<double> a, b;
    pairs(lag, a, b);
    const double r = a.size() >= 3 ? avp::Correlation(a, b) : kNaN;
    if (lag == 0) s.r = r;
    if (std::isfinite(r) && !(r <= s.best_r)) s.best_r = r, s.best_lag = lag;
  }
  return s;
}

void GatherClip(const ClipTransfer& c, double FaceMeasures::*measure, int lag,
                std::vector<double>& a, std::vector<double>& b) {
  for (long i = 0; i < long(c.speaker.size()); ++i) {
    const long j = i + lag;
    if (j < 0 || j >= long(c.avatar.size()) || !c.speaker[std::size_t(i)].face ||
        !c.avatar[std::size_t(j)].face)
      continue;
    a.push_back(c.speaker[std::size_t(i)].*measure);
    b.push_back(c.avatar[std::size_t(j)].*measure);
  }
}

double FisherMean(const std::vector<ClipTransfer>& clips, MeasureScore ClipTransfer::*score) {
  double z = 0;
  int n = 0;
  for (const ClipTransfer& c : clips) {
    const double r = (c.*score).r;
    if (!std::isfinite(r)) continue;
    z += std::atanh(std::clamp(r, -0.9999, 0.9999));
    ++n;
  }
  return n ? std::tanh(z / n) : kNaN;
}

// A mouth crop for the contact sheet: a box 0.9 x 0.6 outer-eye-corner distances about the
// lips' centre, scaled to kCropW x kCropH.
constexpr int kCropW = 144, kCropH = 96;

Image MouthCrop(const Image& frame, const Shape68& s) {
  double cx = 0, cy = 0;
  for (int i = landmark::kOuterLipFirst; i <= landmark::kInnerLipLast; ++i)
    cx += s[i].x / 20, cy += s[i].y / 20;
  const Point2 l = s[landmark::kRightEyeOuterCorner], r = s[landmark::kLeftEyeOuterCorner];
  const double iod = std::hypot(r.x - l.x, r.y - l.y);
  const double w = 0.9 * iod, h = w * kCropH / kCropW;
  // Rows and columns outside the frame are filled grey.
  const cv::Mat src = video::AsMat(frame);
  cv::Mat affine = (cv::Mat_<double>(2, 3) << kCropW / w, 0, -(cx - w / 2) * kCropW / w, 0,
                    kCropH / h, -(cy - h / 2) * kCropH / h);
  cv::Mat out;
  cv::warpAffine(src, out, affine, cv::Size(kCropW, kCropH), cv::INTER_AREA, cv::BORDER_CONSTANT,
                 cv::Scalar(128, 128, 128));
  return video::ToImage(out);
}

// Whether a frame at time t may be one of the clip's b/p/m closures the sheet shows: within
// 0.1 s of a bilabial word (the windows above, with room for another frame rate).
bool NearBilabial(const std::vector<io::AlignedWord>& words, double t) {
  for (const io::AlignedWord& w : words)
    if (eval::ClassifyGridWord(w.word) == eval::LabialClass::kBilabial && t >= w.start_s - 0.1 &&
        t <= w.end_s + 0.1)
      return true;
  return false;
}

// Tracks `path` and fits it (ParamsForInput), keeping the mouth crops of the frames near the
// b/p/m words of `words` when `crops` is given.
pipeline::ParamsTrack TrackWithCrops(const fs::path& path, const pipeline::ParamsOptions& options,
                                     tracking::FaceTracker& tracker,
                                     const std::vector<io::AlignedWord>& words,
                                     std::map<int, Image>* crops) {
  tracking::FrameCallback on_frame;
  if (crops)
    on_frame = [&](const Frame& frame, const TrackRecord& record) {
      if (record.success && NearBilabial(words, frame.timestamp_s))
        (*crops)[frame.index] = MouthCrop(frame.image, record.landmarks);
      return true;
    };
  return pipeline::ParamsForInput(path.string(), options, &tracker, on_frame);
}

struct SheetPair {
  Image speaker, avatar;
  std::string label;
};

void WriteSheet(const fs::path& path, const std::vector<SheetPair>& pairs) {
  constexpr int kColumns = 3, kLabel = 18, kGap = 8;
  const int rows = std::max<int>(1, int((pairs.size() + kColumns - 1) / kColumns));
  const int cell_w = 2 * kCropW + kGap, cell_h = kCropH + kLabel;
  cv::Mat sheet(rows * cell_h + kLabel, kColumns * cell_w, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::putText(sheet, "speaker | avatar at the speaker's b/p/m closures", {4, 13},
              cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const int x = int(i % kColumns) * cell_w, y = kLabel + int(i / kColumns) * cell_h;
    for (const auto& [image, dx] : {std::pair{&pairs[i].speaker, 0}, {&pairs[i].avatar, kCropW}})
      if (!image->empty()) video::AsMat(*image).copyTo(sheet(cv::Rect(x + dx, y, kCropW, kCropH)));
    cv::putText(sheet, pairs[i].label, {x + 2, y + kCropH + 13}, cv::FONT_HERSHEY_SIMPLEX, 0.38,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  video::SaveImage(path, video::ToImage(sheet));
}

// A folder for the renders that is removed with everything in it when the run ends.
class ScratchFolder {
 public:
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "avpuppet-transfer-XXXXXX").string();
    if (!mkdtemp(pattern.data()))
      throw std::runtime_error("cannot create a temporary folder in " +
                               fs::temp_directory_path().string());
    path_ = pattern;
  }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

void ClosureCounts::Add(const ClosureCounts& o) {
  bilabial_words += o.bilabial_words;
  speaker_closed += o.speaker_closed;
  both_closed += o.both_closed;
  other_words += o.other_words;
  false_closed += o.false_closed;
}

std::string TransferOptions::Check() const {
  if (!(closed_fraction > 0 && closed_fraction < 1))
    return "the closed fraction must lie between 0 and 1";
  if (max_lag < 0 || max_lag > 25) return "the lag searched must be 0..25 frames";
  if (frame_like_speaker && render.scene.view != puppet::View::kFront)
    return "framing like the speaker needs the front view";
  return params.Check();
}

ClipTransfer CompareFaces(std::string name, std::vector<FaceMeasures> speaker,
                          std::vector<FaceMeasures> avatar, std::vector<io::AlignedWord> words,
                          double fps, const TransferOptions& options) {
  ClipTransfer c;
  c.name = std::move(name);
  c.fps = fps;
  c.speaker = std::move(speaker);
  c.avatar = std::move(avatar);
  c.avatar.resize(c.speaker.size());
  c.words = std::move(words);
  for (std::size_t i = 0; i < c.speaker.size(); ++i)
    c.faces_both += c.speaker[i].face && c.avatar[i].face;
  for (auto [score, measure] : {std::pair{&ClipTransfer::opening, &FaceMeasures::opening},
                                {&ClipTransfer::width, &FaceMeasures::width},
                                {&ClipTransfer::jaw, &FaceMeasures::jaw},
                                {&ClipTransfer::corners, &FaceMeasures::corners},
                                {&ClipTransfer::brows, &FaceMeasures::brows},
                                {&ClipTransfer::eyelid, &FaceMeasures::eyelid}})
    c.*score = ScoreLags(options.max_lag, [&, measure = measure](int lag, auto& a, auto& b) {
      GatherClip(c, measure, lag, a, b);
    });
  c.speaker_p2 = OpeningPercentile(c.speaker, 2);
  c.speaker_p95 = OpeningPercentile(c.speaker, 95);
  c.avatar_p2 = OpeningPercentile(c.avatar, 2);
  c.avatar_p95 = OpeningPercentile(c.avatar, 95);
  if (c.words.empty()) return c;

  const long n = long(c.speaker.size());
  const auto speaker_level = [&](long i) {
    return (c.speaker[std::size_t(i)].opening - c.speaker_p2) / (c.speaker_p95 - c.speaker_p2);
  };
  const auto avatar_level = [&](long i) {
    return (c.avatar[std::size_t(i)].opening - c.avatar_p2) / (c.avatar_p95 - c.avatar_p2);
  };
  for (std::size_t k = 0; k < c.words.size(); ++k) {
    const io::AlignedWord& w = c.words[k];
    const eval::LabialClass kind = eval::ClassifyGridWord(w.word);
    if (kind == eval::LabialClass::kSilence) {
      if (k != 0) continue;
      // The leading silence: each face's mean opening there, over its own P95.
      const long end = std::clamp(std::lround(w.end_s * fps), 0L, n);
      double s = 0, a = 0;
      int count = 0;
      for (long i = 0; i < end; ++i)
        if (c.speaker[std::size_t(i)].face && c.avatar[std::size_t(i)].face) {
          s += speaker_level(i);
          a += avatar_level(i);
          ++count;
        }
      if (count) {
        c.silence_speaker = s / count;
        c.silence_avatar = a / count;
      }
      continue;
    }
    if (kind == eval::LabialClass::kLabiodental) continue;
    const Window win = WordWindow(w, kind, fps, n);
    const std::optional<bool> s_px = ShutByPixels(c.speaker, win, options.shut_interior);
    const std::optional<bool> a_px = ShutByPixels(c.avatar, win, options.shut_interior);
    if (s_px && a_px) {
      if (kind == eval::LabialClass::kBilabial) {
        ++c.pixel_closures.bilabial_words;
        if (*s_px) {
          ++c.pixel_closures.speaker_closed;
          c.pixel_closures.both_closed += *a_px;
        }
      } else if (!*s_px) {
        ++c.pixel_closures.other_words;
        c.pixel_closures.false_closed += *a_px;
      }
    }
    const long s_min = MostClosed(c.speaker, win), a_min = MostClosed(c.avatar, win);
    if (s_min < 0 || a_min < 0) continue;
    const bool s_shut = speaker_level(s_min) < options.closed_fraction;
    const bool a_shut = avatar_level(a_min) < options.closed_fraction;
    if (kind == eval::LabialClass::kBilabial) {
      ++c.closures.bilabial_words;
      if (!s_shut) continue;
      ++c.closures.speaker_closed;
      c.closures.both_closed += a_shut;
      // Two b/p/m words next to each other can close on one frame: it is listed once.
      if (c.closure_frames.empty() || c.closure_frames.back() != int(s_min))
        c.closure_frames.push_back(int(s_min));
    } else if (!s_shut) {
      ++c.closures.other_words;
      c.closures.false_closed += a_shut;
    }
  }
  return c;
}

void PoolClips(TransferReport& report, const TransferOptions& options) {
  for (auto [score, measure] : {std::pair{&TransferReport::opening, &FaceMeasures::opening},
                                {&TransferReport::width, &FaceMeasures::width},
                                {&TransferReport::jaw, &FaceMeasures::jaw},
                                {&TransferReport::corners, &FaceMeasures::corners},
                                {&TransferReport::brows, &FaceMeasures::brows},
                                {&TransferReport::eyelid, &FaceMeasures::eyelid}})
    report.*score = ScoreLags(options.max_lag, [&, measure = measure](int lag, auto& a, auto& b) {
      for (const ClipTransfer& c : report.clips) GatherClip(c, measure, lag, a, b);
    });
  report.mean_r_opening = FisherMean(report.clips, &ClipTransfer::opening);
  report.mean_r_width = FisherMean(report.clips, &ClipTransfer::width);
  report.mean_r_jaw = FisherMean(report.clips, &ClipTransfer::jaw);
  report.mean_r_corners = FisherMean(report.clips, &ClipTransfer::corners);
  report.mean_r_brows = FisherMean(report.clips, &ClipTransfer::brows);
  report.mean_r_eyelid = FisherMean(report.clips, &ClipTransfer::eyelid);
  report.closures = {};
  report.pixel_closures = {};
  double s = 0, a = 0;
  int n = 0;
  for (const ClipTransfer& c : report.clips) {
    report.closures.Add(c.closures);
    report.pixel_closures.Add(c.pixel_closures);
    if (std::isfinite(c.silence_speaker) && std::isfinite(c.silence_avatar))
      s += c.silence_speaker, a += c.silence_avatar, ++n;
  }
  report.silence_speaker = n ? s / n : kNaN;
  report.silence_avatar = n ? a / n : kNaN;
}

TransferReport EvaluateTransfer(const std::vector<TransferClip>& clips,
                                const TransferOptions& options) {
  if (const std::string why = options.Check(); !why.empty()) throw std::invalid_argument(why);
  if (clips.empty()) throw std::invalid_argument("no clips to evaluate");
  const auto start = std::chrono::steady_clock::now();
  // Every alignment is read before any work, so that a bad one fails at once.
  std::vector<std::vector<io::AlignedWord>> words;
  for (const TransferClip& clip : clips)
    words.push_back(clip.align.empty() ? std::vector<io::AlignedWord>{}
                                       : io::ReadGridAlign(clip.align));
  const std::unique_ptr<tracking::FaceTracker> tracker =
      tracking::CreateFaceTracker(options.tracking);
  ScratchFolder scratch;
  TransferReport report;
  report.avatar = options.render.avatar.name;
  std::vector<SheetPair> sheet;
  const auto cancelled = [&] { return options.cancelled && options.cancelled(); };
  for (std::size_t k = 0; k < clips.size(); ++k) {
    if (cancelled()) throw std::runtime_error("interrupted");
    const TransferClip& clip = clips[k];
    const std::string name = clip.video.stem().string();
    if (options.progress) options.progress(name, int(k), int(clips.size()));
    const bool crops = !options.sheet.empty() && !words[k].empty();
    std::map<int, Image> speaker_crops, avatar_crops;
    // The speaker: as `avpuppet puppet` sees the clip.
    const pipeline::ParamsTrack speaker = TrackWithCrops(
        clip.video, options.params, *tracker, words[k], crops ? &speaker_crops : nullptr);
    const double fps = puppet::TrackFps(speaker.track);
    // The avatar, driven by the speaker's track and rendered.
    puppet::RenderJobOptions render = options.render;
    render.source = clip.video;
    render.audio.clear();
    render.side_by_side = false;
    render.frame_like_speaker = options.frame_like_speaker;
    render.progress = nullptr;
    render.cancelled = options.cancelled;
    const fs::path video = (options.keep_renders.empty() ? scratch.path() : options.keep_renders) /
                           (name + "-avatar.mp4");
    puppet::RenderAvatarVideo(speaker.track, video, render);
    if (cancelled()) throw std::runtime_error("interrupted");
    // The render, tracked with the same tracker and measured in its own head frame.
    pipeline::ParamsTrack avatar;
    try {
      avatar = TrackWithCrops(video, {}, *tracker, words[k], crops ? &avatar_crops : nullptr);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(name + ": the avatar's render: " + e.what());
    }
    if (options.keep_renders.empty()) fs::remove(video);
    ClipTransfer c = CompareFaces(name, MeasureFaces(speaker.track), MeasureFaces(avatar.track),
                                  words[k], fps, options);
    for (const int f : c.closure_frames) {
      const auto s = speaker_crops.find(f), a = avatar_crops.find(f);
      char label[160];
      std::snprintf(label, sizeof label, "%s frame %d", name.c_str(), f);
      sheet.push_back({s == speaker_crops.end() ? Image() : s->second,
                       a == avatar_crops.end() ? Image() : a->second, label});
    }
    report.clips.push_back(std::move(c));
  }
  if (options.progress) options.progress("", int(clips.size()), int(clips.size()));
  PoolClips(report, options);
  if (!options.sheet.empty()) WriteSheet(options.sheet, sheet);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

std::string ClipCsv(const ClipTransfer& c) {
  std::string out =
      "frame,time_s,speaker_face,avatar_face,speaker_opening,avatar_opening,speaker_width,"
      "avatar_width,speaker_jaw,avatar_jaw,speaker_eyelid,avatar_eyelid,speaker_corners,"
      "avatar_corners,speaker_brows,avatar_brows,word\n";
  const auto cell = [](bool face, double v) {
    if (!face) return std::string();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", v);
    return std::string(buf);
  };
  for (std::size_t i = 0; i < c.speaker.size(); ++i) {
    const FaceMeasures& s = c.speaker[i];
    const FaceMeasures& a = c.avatar[i];
    const double t = double(i) / c.fps;
    std::string word;
    for (const io::AlignedWord& w : c.words)
      if (t >= w.start_s && t < w.end_s) word = w.word;
    char head[64];
    std::snprintf(head, sizeof head, "%zu,%.3f,%d,%d,", i, t, int(s.face), int(a.face));
    out += head;
    out += cell(s.face, s.opening) + "," + cell(a.face, a.opening) + "," + cell(s.face, s.width) +
           "," + cell(a.face, a.width) + "," + cell(s.face, s.jaw) + "," + cell(a.face, a.jaw) +
           "," + cell(s.face, s.eyelid) + "," + cell(a.face, a.eyelid) + "," +
           cell(s.face, s.corners) + "," + cell(a.face, a.corners) + "," + cell(s.face, s.brows) +
           "," + cell(a.face, a.brows) + "," + word + "\n";
  }
  return out;
}

std::string FormatTransferReport(const TransferReport& report) {
  std::string out;
  char line[512];
  const auto percent = [](int a, int b) { return b ? 100.0 * a / b : kNaN; };
  std::snprintf(line, sizeof line, "%-12s %6s %7s %7s %7s %7s %7s %7s %4s %11s %9s %9s\n", "clip",
                "faces", "r_open", "r_width", "r_jaw", "r_corner", "r_brows", "r_lids", "lag",
                "closures", "false", "silence");
  out += line;
  for (const ClipTransfer& c : report.clips) {
    char closures[32] = "", falses[32] = "", silence[32] = "";
    if (!c.words.empty()) {
      std::snprintf(closures, sizeof closures, "%d/%d", c.closures.both_closed,
                    c.closures.speaker_closed);
      std::snprintf(falses, sizeof falses, "%d/%d", c.closures.false_closed,
                    c.closures.other_words);
      std::snprintf(silence, sizeof silence, "%+.2f", c.silence_avatar - c.silence_speaker);
    }
    std::snprintf(line, sizeof line,
                  "%-12s %6d %7.3f %7.3f %7.3f %7.3f %7.3f %7.3f %+4d %11s %9s %9s\n",
                  c.name.c_str(), c.faces_both, c.opening.r, c.width.r, c.jaw.r, c.corners.r,
                  c.brows.r, c.eyelid.r, c.opening.best_lag, closures, falses, silence);
    out += line;
  }
  std::snprintf(line, sizeof line,
                "pooled over %zu clips (%s): inner-lip opening r = %.3f (best %.3f at lag %+d), "
                "mouth width r = %.3f, jaw drop r = %.3f, lip-corner lift r = %.3f, brow raise r = "
                "%.3f, eyelid closure r = %.3f; per-clip mean r (Fisher z): %.3f, %.3f, %.3f, "
                "%.3f, %.3f, %.3f\n",
                report.clips.size(), report.avatar.c_str(), report.opening.r, report.opening.best_r,
                report.opening.best_lag, report.width.r, report.jaw.r, report.corners.r,
                report.brows.r, report.eyelid.r, report.mean_r_opening, report.mean_r_width,
                report.mean_r_jaw, report.mean_r_corners, report.mean_r_brows,
                report.mean_r_eyelid);
  out += line;
  const ClosureCounts& k = report.closures;
  if (k.bilabial_words) {
    std::snprintf(
        line, sizeof line,
        "b/p/m words: the speaker's lips close in %d of %d; the avatar's close in %d of "
        "those (%.0f %%); false closures in %d of %d other words (%.0f %%); leading "
        "silence level (0 the face's 2nd, 1 its 95th percentile opening): speaker %.2f, avatar "
        "%.2f (difference %+.2f)\n",
        k.speaker_closed, k.bilabial_words, k.both_closed, percent(k.both_closed, k.speaker_closed),
        k.false_closed, k.other_words, percent(k.false_closed, k.other_words),
        report.silence_speaker, report.silence_avatar,
        report.silence_avatar - report.silence_speaker);
    out += line;
  }
  const ClosureCounts& px = report.pixel_closures;
  if (px.bilabial_words) {
    std::snprintf(line, sizeof line,
                  "judged by the pixels between the lips: the speaker's close in %d of %d b/p/m "
                  "words; the avatar's in %d of those (%.0f %%); false closures in %d of %d other "
                  "words (%.0f %%)\n",
                  px.speaker_closed, px.bilabial_words, px.both_closed,
                  percent(px.both_closed, px.speaker_closed), px.false_closed, px.other_words,
                  percent(px.false_closed, px.other_words));
    out += line;
  }
  std::snprintf(line, sizeof line, "%.1f s\n", report.seconds);
  out += line;
  return out;
}

}  // namespace avp::transfer

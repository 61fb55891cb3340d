#include "avpuppet/stimuli/stimuli_job.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include "avpuppet/articulatory/params_table.h"
#include "avpuppet/avatar/face_mapping.h"
#include "avpuppet/core/atomic_file.h"
#include "avpuppet/core/geometry.h"
#include "avpuppet/pipeline/params_pipeline.h"
#include "avpuppet/stimuli/noise.h"
#include "avpuppet/video/ffmpeg_encoder.h"
#include "avpuppet/video/ffprobe.h"
#include "avpuppet/video/opencv_interop.h"

namespace avp::stimuli {
namespace fs = std::filesystem;

std::string StimuliOptions::Check() const {
  if (snrs.empty()) return "no SNR conditions";
  if (!(before_s >= 0) || !(after_s >= 0)) return "the margins must not be negative";
  if (!(peak_limit > 0 && peak_limit <= 1)) return "the peak limit must be in (0, 1]";
  if (!(noise_bandwidth_hz > 0)) return "the noise bandwidth must be positive";
  if (!std::isfinite(audio_offset_s) || std::fabs(audio_offset_s) > 10.0)
    return "the audio offset must be within +-10 s";
  return segment.Check();
}

namespace {

// The order of each condition's files and manifest rows.
constexpr Modality kFileOrder[4] = {Modality::kHAV, Modality::kAAV, Modality::kHAO, Modality::kAAO};

constexpr const char* kRefusal = "choose a new folder for the stimuli";

// The sound on the video's clock: sample 0 at the first frame.
video::AudioTrack OnVideoClock(video::AudioTrack track) {
  const auto shift = static_cast<std::ptrdiff_t>(std::lround(track.start_s * track.sample_rate));
  if (shift > 0)
    track.samples.insert(track.samples.begin(), std::size_t(shift), 0.0f);
  else if (shift < 0)
    track.samples.erase(track.samples.begin(),
                        track.samples.begin() +
                            std::min<std::ptrdiff_t>(-shift, std::ptrdiff_t(track.samples.size())));
  track.start_s = 0.0;
  return track;
}

// Inner-lip gap (the mean distance of the facing inner-lip points) over the inter-ocular
// distance.
double LipOpening(const Shape68& s) {
  double sum = 0.0;
  for (const auto& [upper, lower] : landmark::kInnerLipPairs) sum += Distance(s[upper], s[lower]);
  const double gap = sum / double(landmark::kInnerLipPairs.size());
  return gap / std::max(InterocularDistance(s), 1e-9);
}

// An even-sized copy (x264's 4:2:0 needs even sides): drops the last column / row if odd.
Image EvenSized(const Image& image) {
  const int w = image.width() & ~1, h = image.height() & ~1;
  if (w == image.width() && h == image.height()) return image;
  Image out(w, h, image.channels());
  for (int y = 0; y < h; ++y) std::copy_n(image.row(y), out.stride(), out.row(y));
  return out;
}

void EncodeFrames(const std::vector<const Image*>& frames, double fps, const fs::path& path,
                  const std::string& pass, const StimuliOptions& options) {
  video::EncoderOptions e;
  e.width = frames.front()->width();
  e.height = frames.front()->height();
  e.fps = fps;
  e.preset = options.x264_preset;
  e.crf = options.crf;
  video::FfmpegEncoder encoder(path, e);
  const int total = int(frames.size());
  for (int k = 0; k < total; ++k) {
    encoder.Write(*frames[std::size_t(k)]);
    ReportPass(options.progress, pass, k + 1, total);
  }
  encoder.Commit();
}

std::string Fixed(double x, int digits) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", digits, x);
  return text;
}

std::string FileName(const std::string& item, Modality modality, const Snr& snr) {
  return item + "_" + std::string(ModalityName(modality)) + "_" + (snr ? "snr" : "") +
         SnrName(snr) + ".mp4";
}

// An item whose videos are made and whose sound waits for the level of the whole set.
struct PendingItem {
  ItemResult result;
  std::vector<float> speech;               // the cut's sound, as recorded
  std::vector<std::vector<float>> noises;  // per condition, at the recording's level
  fs::path silent[4];                      // HAV, AAV, HAO, AAO without sound
  double speech_rms = 0.0;                 // of the speech part
  double peak_over_rms = 0.0;              // largest |mixture| / speech_rms over the conditions
};

// A tracking pass's frame callback reporting `pass` over the frames of `video`.
tracking::FrameCallback FramesOf(const std::string& pass, const fs::path& video,
                                 const StimuliOptions& options) {
  if (!options.progress) return {};
  video::SourceOptions source;
  source.path = video;
  return [&options, pass, total = video::ExpectedFrames(source)](const Frame& frame,
                                                                 const TrackRecord&) {
    options.progress(pass, frame.index + 1, total);
    return true;
  };
}

// Without a model, one per speaker (the list's `speaker` column; empty is one speaker),
// calibrated on all of that speaker's recordings together: a single VCV recording of a second or
// two holds too few frames, and too little of the repertoire, to find the speaker's jaw and lip
// components (on GRID, a model calibrated on one 3 s clip followed the chin with jaw1 but
// correlated only 0.11 with the inner-lip opening). Each recording's track (with what the
// appearance maps read) is kept in `tracked`, so that it is tracked once.
std::map<std::string, articulatory::ArticulatoryModel> SpeakerModels(
    const std::vector<Recording>& recordings, const StimuliOptions& options,
    std::vector<pipeline::TrackedInput>& tracked) {
  std::map<std::string, std::vector<Shape68>> shapes;
  pipeline::ParamsOptions params_options;
  params_options.appearance = options.appearance;
  for (std::size_t i = 0; i < recordings.size(); ++i) {
    const Recording& rec = recordings[i];
    if (options.log) options.log(rec.item + ": tracking " + rec.video.string());
    auto tracker = tracking::CreateFaceTracker(options.tracking);  // as for a recording alone
    tracked.push_back(pipeline::TrackInput(
        rec.video.string(), params_options, tracker.get(),
        FramesOf(InputPass("tracking", rec.video, i, recordings.size()), rec.video, options)));
    std::vector<Shape68>& s = shapes[rec.speaker];
    for (const TrackRecord& r : tracked.back().input.records)
      if (r.success) s.push_back(r.landmarks);
  }
  std::map<std::string, articulatory::ArticulatoryModel> models;
  for (const auto& [speaker, s] : shapes) {
    try {
      models[speaker] = articulatory::CalibrateSpeaker(s, {}, options.prior);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("speaker '" + speaker + "': " + e.what());
    }
  }
  return models;
}

void Log(const StimuliOptions& options, const std::string& message) {
  if (options.log) options.log(message);
}

// Tracks (unless `tracked` holds the recording's track already) and fits the whole recording,
// keeping the frames of the cut (the speech and its margins, within the sound), and sets the
// cut's frames and samples in `out`.
pipeline::ParamsTrack TrackCut(const RecordingAudio& audio, const StimuliOptions& options,
                               std::optional<pipeline::TrackedInput> tracked, ItemResult& out,
                               std::map<int, Image>& frames) {
  const Recording& rec = out.recording;
  const std::vector<float>& samples = audio.track.samples;
  const int sr = audio.track.sample_rate;
  const Segmentation& seg = out.segmentation;
  video::SourceOptions source;
  source.path = rec.video;
  std::unique_ptr<video::VideoSource> video = video::VideoSource::Open(source);
  out.fps = video->Info().output_fps;
  const double fps = out.fps;
  if (!(fps > 0))
    throw std::runtime_error(rec.Where() + ": " + rec.video.string() + ": no frame rate");
  const double audio_end = double(samples.size()) / sr;
  const double keep_start = std::max(0.0, seg.onset_s - options.before_s);
  const double keep_end = std::min(audio_end, seg.offset_s + options.after_s);
  const int f0 = static_cast<int>(std::floor(keep_start * fps + 1e-6));
  // The last frame must still have sound under it all.
  int f1 = std::min(static_cast<int>(std::ceil(keep_end * fps - 1e-6)),
                    static_cast<int>(std::floor(audio_end * fps + 1e-6)));
  const auto keep = [&](const Frame& frame) {
    if (frame.index >= f0 && frame.index < f1) frames[frame.index] = EvenSized(frame.image);
  };
  pipeline::ParamsOptions params_options;
  params_options.model = options.model;
  params_options.appearance = options.appearance;
  pipeline::ParamsTrack params;
  if (tracked) {
    // Tracked already (for the speaker's model): only the cut's frames are decoded again.
    const std::string pass = "decoding the cut of " + rec.item;
    Frame frame;
    while (video->Read(&frame) && frame.index < f1) {
      keep(frame);
      ReportPass(options.progress, pass, frame.index + 1, f1);
    }
    params = pipeline::FitInput(std::move(*tracked), params_options);
  } else {
    video.reset();
    auto tracker = tracking::CreateFaceTracker(options.tracking);
    Log(options, rec.item + ": tracking " + rec.video.string());
    const tracking::FrameCallback report =
        FramesOf(InputPass("tracking", rec.video, 0, 1), rec.video, options);
    params = pipeline::ParamsForInput(rec.video.string(), params_options, tracker.get(),
                                      [&](const Frame& frame, const TrackRecord& record) {
                                        keep(frame);
                                        return !report || report(frame, record);
                                      });
  }
  f1 = std::min(f1, static_cast<int>(params.track.size()));
  if (f1 - f0 < 2 || int(frames.size()) < f1 - f0)
    throw std::runtime_error(rec.Where() + ": " + rec.video.string() +
                             ": the video is shorter than the speech in its sound");
  out.first_frame = f0;
  out.frame_count = f1 - f0;
  out.first_sample = std::llround(f0 / fps * sr);
  out.sample_count = std::llround((f1 - f0) / fps * sr);
  if (out.first_sample + out.sample_count > std::int64_t(samples.size()))
    out.sample_count = std::int64_t(samples.size()) - out.first_sample;
  out.offset_samples = std::llround(options.audio_offset_s * sr);
  const std::int64_t speech_first =
      std::llround(seg.onset_s * sr) - out.first_sample + out.offset_samples;
  const std::int64_t speech_last =
      std::llround(seg.offset_s * sr) - out.first_sample + out.offset_samples;
  if (out.offset_samples != 0 && (speech_first < 0 || speech_last > out.sample_count)) {
    const double before = double(speech_first) / sr,
                 after = double(out.sample_count - speech_last) / sr;
    throw std::runtime_error(rec.Where() + ": " + rec.video.string() + ": the audio offset of " +
                             Fixed(1000.0 * options.audio_offset_s, 0) +
                             " ms moves the speech out of its clip (" + Fixed(before, 3) +
                             " s before it, " + Fixed(after, 3) +
                             " s after): widen the margin (--before, --after)");
  }
  out.speech_first = std::clamp<std::int64_t>(speech_first, 0, out.sample_count - 1);
  out.speech_last = std::clamp<std::int64_t>(speech_last, out.speech_first + 1, out.sample_count);
  return params;
}

// The rest image: the most closed lips in the leading margin (else anywhere in the cut).
void FindRestFrame(const std::vector<TrackRecord>& records, ItemResult& out) {
  const int f0 = out.first_frame, f1 = out.first_frame + out.frame_count;
  const int onset_frame =
      std::clamp(static_cast<int>(std::floor(out.segmentation.onset_s * out.fps)), f0, f1 - 1);
  int rest = -1;
  double best = std::numeric_limits<double>::infinity();
  for (auto [first, last] : {std::pair{f0, onset_frame + 1}, {f0, f1}}) {
    for (int i = first; i < last; ++i) {
      const TrackRecord& r = records[std::size_t(i)];
      if (!r.success) continue;
      const double opening = LipOpening(r.landmarks);
      if (opening < best) best = opening, rest = i;
    }
    if (rest >= 0) break;
  }
  if (rest < 0)
    throw std::runtime_error(out.recording.Where() + ": no face in any frame of the cut of " +
                             out.recording.video.string());
  out.rest_frame = rest;
  out.rest_lip_opening = best;
}

// The four silent videos: the human cut and still (encoded), the avatar cut and at rest
// (rendered).
void MakeSilentVideos(const std::map<int, Image>& frames,
                      const std::vector<articulatory::ParamsRecord>& track, const fs::path& work,
                      const StimuliOptions& options, PendingItem& pending) {
  const ItemResult& out = pending.result;
  const Recording& rec = out.recording;
  const int f0 = out.first_frame, f1 = out.first_frame + out.frame_count, rest = out.rest_frame;
  const double fps = out.fps;
  Log(options, rec.item + ": " + std::to_string(out.frame_count) + " frames from " +
                   std::to_string(f0) + ", speech " + Fixed(out.segmentation.onset_s, 3) + "-" +
                   Fixed(out.segmentation.offset_s, 3) + " s, rest frame " + std::to_string(rest));
  puppet::RenderJobOptions render = options.avatar;
  // Framed like the speaker: the human frames scaled to the avatar's height, the avatar's camera
  // placed on the speaker's eyes (the track's own pixels).
  const Image& first = frames.at(f0);
  std::optional<puppet::SpeakerFraming> framing;
  if (options.frame_like_speaker && render.scene.view == puppet::View::kFront)
    framing = puppet::FramingOfTrack(track, first.width(), first.height());
  std::map<int, Image> scaled;
  const auto human = [&](int i) -> const Image* {
    if (!framing) return &frames.at(i);
    auto it = scaled.find(i);
    if (it == scaled.end()) {
      const Image& source = frames.at(i);
      Image image(render.width, render.height, source.channels());
      cv::resize(video::AsMat(source), video::AsMat(image), cv::Size(render.width, render.height),
                 0, 0, render.height < source.height() ? cv::INTER_AREA : cv::INTER_CUBIC);
      it = scaled.emplace(i, std::move(image)).first;
    }
    return &it->second;
  };
  if (framing) {
    render.width = static_cast<int>(
        std::lround(double(first.width()) * render.height / first.height() / 2.0) * 2);
  }
  std::vector<const Image*> cut, still(std::size_t(out.frame_count), human(rest));
  for (int i = f0; i < f1; ++i) cut.push_back(human(i));
  pending.result.human_width = cut.front()->width();
  pending.result.human_height = cut.front()->height();
  pending.result.avatar_width = render.width;
  pending.result.avatar_height = render.height;
  pending.result.framing = framing ? "speaker" : "own";
  fs::path* silent = pending.silent;
  for (int m = 0; m < 4; ++m)
    silent[m] = work / (rec.item + "_" + std::string(ModalityName(kFileOrder[m])) + "_silent.mp4");
  const auto pass = [&](const char* what, int m) {
    return what + rec.item + " " + std::string(ModalityName(kFileOrder[m]));
  };
  EncodeFrames(cut, fps, silent[0], pass("encoding ", 0), options);
  EncodeFrames(still, fps, silent[2], pass("encoding ", 2), options);
  render.fps = fps;
  render.audio.clear();
  render.source.clear();
  render.side_by_side = false;
  if (options.appearance) render.mapping.eyelids = avatar::EyelidSource::kRecord;
  // The face states of the whole recording (the closed-rest rule calibrated on all of it), cut.
  const std::vector<FaceState> states = avatar::FaceStatesForTrack(
      track, render.mapping, render.manipulations, render.aperture, render.avatar.retarget.get());
  const std::vector<FaceState> moving(states.begin() + f0, states.begin() + f1);
  // The avatar at rest: the rest frame's head pose and eyes, the mouth closed as the paper's
  // still images show it.
  const std::vector<FaceState> resting(std::size_t(out.frame_count),
                                       avatar::RestFaceState(states[std::size_t(rest)]));
  Log(options, rec.item + ": rendering the avatar (" + render.avatar.name + ")");
  for (int m : {1, 3}) {
    if (options.progress)
      render.progress = [&options, name = pass("rendering ", m)](int done, int total) {
        options.progress(name, done, total);
      };
    puppet::RenderFaceStates(m == 1 ? moving : resting, 0.0, silent[m], render, framing);
  }
}

// <item>_params.csv in `staging`: the cut's frames as measured beside what the avatar was driven
// with, the driven values from the whole recording's track (as the avatar's face states are),
// frames and times from the clip's start.
void WriteParams(const pipeline::ParamsTrack& params, const fs::path& staging,
                 const StimuliOptions& options, ItemResult& out) {
  const std::vector<articulatory::ParamsRecord>& track = params.track;
  const std::vector<articulatory::ParamsRecord> driven =
      avatar::DrivenTrack(track, options.avatar.manipulations);
  out.params_file = out.recording.item + "_params.csv";
  articulatory::ParamsCsvWriter table(staging / out.params_file,
                                      articulatory::LandmarkColumns::kObserved, false,
                                      articulatory::DrivenColumns::kBesideMeasured);
  const int f0 = out.first_frame;
  const double start = track[std::size_t(f0)].timestamp_s;
  for (int i = f0; i < f0 + out.frame_count; ++i) {
    articulatory::ParamsRecord measured = track[std::size_t(i)], moved = driven[std::size_t(i)];
    for (articulatory::ParamsRecord* r : {&measured, &moved}) {
      r->frame = i - f0;
      r->timestamp_s = std::max(0.0, r->timestamp_s - start);
    }
    table.Write(measured, nullptr, &moved);
  }
  articulatory::ParamsMetadata metadata = pipeline::ParamsMetadataOf(params);
  metadata.source = out.recording.video.string() + ", frames " + std::to_string(f0) + " to " +
                    std::to_string(f0 + out.frame_count - 1) + " (the AAV clips' frames 0 to " +
                    std::to_string(out.frame_count - 1) + ")";
  table.Commit(metadata);
}

// The cut's sound and the noise of each condition, at the recording's level.
void MakeNoises(const std::vector<float>& samples, const StimuliOptions& options,
                PendingItem& pending) {
  ItemResult& out = pending.result;
  // The recording's sound under the cut, shifted by the offset; silence outside the recording.
  pending.speech.assign(std::size_t(out.sample_count), 0.0f);
  for (std::int64_t k = 0; k < out.sample_count; ++k) {
    const std::int64_t s = out.first_sample + k - out.offset_samples;
    if (s >= 0 && s < std::int64_t(samples.size()))
      pending.speech[std::size_t(k)] = samples[std::size_t(s)];
  }
  const std::vector<float>& speech = pending.speech;
  const auto first = std::size_t(out.speech_first), last = std::size_t(out.speech_last);
  out.noise_bandwidth = std::min(options.noise_bandwidth_hz / out.sample_rate, 0.45);
  pending.speech_rms = std::sqrt(MeanPower(speech, first, last));
  for (const Snr& snr : options.snrs) {
    ConditionResult c;
    c.snr = snr;
    std::vector<float> noise(speech.size(), 0.0f);
    if (snr) {
      c.seed = NoiseSeed(options.seed, out.recording.item, SnrName(snr));
      noise = NoiseAtSnr(speech, first, last, *snr, c.seed, out.noise_bandwidth);
    }
    for (std::size_t k = 0; k < speech.size(); ++k)
      pending.peak_over_rms = std::max(
          pending.peak_over_rms, std::fabs(double(speech[k]) + noise[k]) / pending.speech_rms);
    pending.noises.push_back(std::move(noise));
    out.conditions.push_back(std::move(c));
  }
}

// An item up to its sound: cut, rest frame, the four silent videos and the noises.
PendingItem PrepareItem(const Recording& rec, std::optional<pipeline::TrackedInput> tracked,
                        const fs::path& staging, const fs::path& work,
                        const StimuliOptions& options) {
  PendingItem pending;
  ItemResult& out = pending.result;
  out.recording = rec;
  const RecordingAudio audio = AnalyseRecordingAudio(rec.video, options.segment);
  out.sample_rate = audio.track.sample_rate;
  out.segmentation = audio.segmentation;
  std::map<int, Image> frames;
  const pipeline::ParamsTrack params = TrackCut(audio, options, std::move(tracked), out, frames);
  FindRestFrame(params.input.records, out);
  MakeSilentVideos(frames, params.track, work, options, pending);
  if (options.write_params) WriteParams(params, staging, options, out);
  MakeNoises(audio.track.samples, options, pending);
  return pending;
}

// Scales the item to `gain`, writes each condition's sound and puts it under the four videos.
void FinishItem(PendingItem& pending, double gain, const fs::path& staging, const fs::path& work,
                const StimuliOptions& options) {
  ItemResult& out = pending.result;
  out.gain = gain;
  const auto first = std::size_t(out.speech_first), last = std::size_t(out.speech_last);
  std::vector<float> speech = pending.speech;
  for (float& x : speech) x = float(x * gain);
  for (std::size_t j = 0; j < out.conditions.size(); ++j) {
    ConditionResult& c = out.conditions[j];
    std::vector<float>& noise = pending.noises[j];
    for (float& x : noise) x = float(x * gain);
    std::vector<float> mixture(speech);
    for (std::size_t k = 0; k < mixture.size(); ++k) {
      mixture[k] += noise[k];
      c.peak = std::max(c.peak, double(std::fabs(mixture[k])));
    }
    c.measured_snr_db =
        c.snr ? SnrDb(speech, noise, first, last) : std::numeric_limits<double>::quiet_NaN();
    const fs::path wav = work / (out.recording.item + "_" + std::to_string(j) + ".wav");
    video::WriteWav(wav, out.sample_rate, mixture);
    for (int m = 0; m < 4; ++m) {
      const std::string name = FileName(out.recording.item, kFileOrder[m], c.snr);
      video::MuxAudio(pending.silent[m], wav, out.sample_rate, staging / name, options.audio);
      c.files.push_back(name);
    }
    fs::remove(wav);
    if (options.keep_signals) {
      c.speech = speech;
      c.noise = std::move(noise);
    }
  }
  for (const fs::path& p : pending.silent) fs::remove(p);
  pending.speech.clear();
  pending.noises.clear();
}

std::string ManifestCsv(const std::vector<ItemResult>& items) {
  std::string csv =
      "file,item,consonant,vowel,modality,snr_db,speaker,width,height,framing,audio_offset_ms\n";
  for (const ItemResult& item : items)
    for (const ConditionResult& c : item.conditions)
      for (int m = 0; m < 4; ++m) {
        const Recording& r = item.recording;
        csv += c.files[std::size_t(m)] + "," + r.item + "," + r.consonant + "," + r.vowel + "," +
               std::string(ModalityName(kFileOrder[m])) + "," + SnrCell(c.snr) + "," + r.speaker;
        const bool avatar = m % 2 == 1;  // kFileOrder: HAV, AAV, HAO, AAO
        csv += "," + std::to_string(avatar ? item.avatar_width : item.human_width) + "," +
               std::to_string(avatar ? item.avatar_height : item.human_height) + "," +
               (avatar ? item.framing : std::string("camera")) + "," +
               Fixed(1000.0 * item.offset_samples / item.sample_rate, 1) + "\n";
      }
  return csv;
}

std::string StimuliJson(const std::vector<ItemResult>& items, double speech_rms_dbfs,
                        const StimuliOptions& o) {
  nlohmann::json j;
  j["format"] = "avpuppet-stimuli";
  j["version"] = 1;
  j["seed"] = o.seed;
  j["before_s"] = o.before_s;
  j["after_s"] = o.after_s;
  j["peak_limit"] = o.peak_limit;
  j["speech_rms_dbfs"] = speech_rms_dbfs;
  j["audio_offset_s"] = o.audio_offset_s;
  j["manipulations"] = o.avatar.manipulations.Describe();
  j["audio"] = {
      {"codec", "aac"}, {"bitrate", o.audio.audio_bitrate}, {"cutoff_hz", o.audio.audio_cutoff_hz}};
  nlohmann::json list = nlohmann::json::array();
  for (const ItemResult& item : items) {
    const Recording& r = item.recording;
    const Segmentation& s = item.segmentation;
    nlohmann::json conditions = nlohmann::json::array();
    for (const ConditionResult& c : item.conditions)
      conditions.push_back(
          {{"snr_db", c.snr ? nlohmann::json(*c.snr) : nlohmann::json()},
           {"seed", c.seed},
           {"measured_snr_db", c.snr ? nlohmann::json(c.measured_snr_db) : nlohmann::json()},
           {"peak", c.peak},
           {"files", c.files}});
    list.push_back({{"item", r.item},
                    {"video", r.video.string()},
                    {"consonant", r.consonant},
                    {"vowel", r.vowel},
                    {"speaker", r.speaker},
                    {"sample_rate", item.sample_rate},
                    {"fps", item.fps},
                    {"onset_s", s.onset_s},
                    {"offset_s", s.offset_s},
                    {"noise_floor_db", s.floor_db},
                    {"speech_peak_db", s.peak_db},
                    {"speech_regions", s.regions},
                    {"cut_start_s", item.cut_start_s()},
                    {"cut_end_s", item.cut_end_s()},
                    {"first_frame", item.first_frame},
                    {"frame_count", item.frame_count},
                    {"first_sample", item.first_sample},
                    {"sample_count", item.sample_count},
                    {"audio_offset_samples", item.offset_samples},
                    {"speech_first_sample", item.speech_first},
                    {"speech_last_sample", item.speech_last},
                    {"rest_frame", item.rest_frame},
                    {"rest_lip_opening", item.rest_lip_opening},
                    {"gain", item.gain},
                    {"noise_bandwidth_hz", item.noise_bandwidth * item.sample_rate},
                    {"gain_db", 20.0 * std::log10(item.gain)},
                    {"human_size", {item.human_width, item.human_height}},
                    {"avatar_size", {item.avatar_width, item.avatar_height}},
                    {"avatar_framing", item.framing},
                    {"params_file", item.params_file.empty() ? nlohmann::json()
                                                             : nlohmann::json(item.params_file)},
                    {"conditions", conditions}});
  }
  j["items"] = list;
  return j.dump(2) + "\n";
}

}  // namespace

RecordingAudio AnalyseRecordingAudio(const fs::path& video, const SegmentOptions& options) {
  if (!fs::exists(video)) throw std::runtime_error(video.string() + ": no such file");
  std::optional<video::AudioTrack> track = video::DecodeAudio(video);
  if (!track) throw std::runtime_error(video.string() + ": no audio stream (stimuli need sound)");
  RecordingAudio out;
  // Segmented as decoded (padding would add digital silence to the floor estimate), then moved
  // onto the video clock.
  try {
    out.segmentation = SegmentSpeech(track->samples, track->sample_rate, options);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(video.string() + ": " + e.what());
  }
  out.segmentation.onset_s += track->start_s;
  out.segmentation.offset_s += track->start_s;
  out.track = OnVideoClock(std::move(*track));
  return out;
}

StimuliResult MakeStimuli(const fs::path& list, const fs::path& output,
                          const StimuliOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (std::string error = options.Check(); !error.empty()) throw std::invalid_argument(error);
  CheckFolderFree(output, kRefusal);
  const std::vector<Recording> recordings = ReadRecordingList(list);
  for (const Recording& r : recordings) {
    if (!fs::exists(r.video))
      throw std::runtime_error(r.Where() + ": " + r.video.string() + ": no such file");
    std::optional<video::AudioStream> audio;
    try {
      audio = video::ProbeAudio(r.video);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(r.Where() + ": " + e.what());
    }
    if (!audio)
      throw std::runtime_error(r.Where() + ": " + r.video.string() +
                               " has no audio stream (stimuli need sound)");
  }

  StimuliResult result;
  StagingFolder staging(output, kRefusal);
  const fs::path work = staging.staging() / ".work";
  fs::create_directories(work);
  const auto where = [&](std::size_t i, const std::runtime_error& e) {
    const std::string message = e.what();
    return message.starts_with(recordings[i].list.string())
               ? std::runtime_error(message)
               : std::runtime_error(recordings[i].Where() + ": " + message);
  };
  std::map<std::string, articulatory::ArticulatoryModel> models;
  std::vector<pipeline::TrackedInput> tracked;
  if (options.model == nullptr) models = SpeakerModels(recordings, options, tracked);
  std::vector<PendingItem> pending;
  for (std::size_t i = 0; i < recordings.size(); ++i) {
    if (options.log)
      options.log("[" + std::to_string(i + 1) + "/" + std::to_string(recordings.size()) + "] " +
                  recordings[i].item);
    try {
      StimuliOptions item_options = options;
      if (options.model == nullptr) item_options.model = &models.at(recordings[i].speaker);
      std::optional<pipeline::TrackedInput> track;
      if (i < tracked.size()) track = std::move(tracked[i]);
      pending.push_back(
          PrepareItem(recordings[i], std::move(track), staging.staging(), work, item_options));
    } catch (const std::runtime_error& e) {
      throw where(i, e);
    }
  }
  // One speech level for the whole set: the loudest at which no mixture of any item exceeds
  // the peak limit; every item's speech part then has that RMS in every file.
  double worst = 0.0;
  for (const PendingItem& p : pending) worst = std::max(worst, p.peak_over_rms);
  const double speech_rms = options.peak_limit / worst;
  result.speech_rms_dbfs = 20.0 * std::log10(speech_rms);
  if (options.log)
    options.log("speech level of every stimulus: " + Fixed(result.speech_rms_dbfs, 1) +
                " dBFS RMS (peaks at most " + Fixed(20.0 * std::log10(options.peak_limit), 1) +
                " dBFS); writing the sound");
  for (std::size_t i = 0; i < pending.size(); ++i) {
    try {
      FinishItem(pending[i], speech_rms / pending[i].speech_rms, staging.staging(), work, options);
    } catch (const std::runtime_error& e) {
      throw where(i, e);
    }
    result.items.push_back(std::move(pending[i].result));
    result.files += 4 * int(options.snrs.size());
  }
  fs::remove_all(work);
  WriteFileAtomically(staging.staging() / "manifest.csv", ManifestCsv(result.items));
  WriteFileAtomically(staging.staging() / "stimuli.json",
                      StimuliJson(result.items, result.speech_rms_dbfs, options));
  staging.Commit();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace avp::stimuli

#include "avpuppet/puppet/render_job.h"

#include <opencv2/imgproc.hpp>

#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <future>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "avpuppet/core/statistics.h"
#include "avpuppet/render/fxaa.h"
#include "avpuppet/render/renderer.h"
#include "avpuppet/video/ffmpeg_encoder.h"
#include "avpuppet/video/ffprobe.h"
#include "avpuppet/video/opencv_interop.h"
#include "avpuppet/video/video_source.h"

namespace avp::puppet {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// A bounded queue between two threads; Close() ends it, Abort() wakes both sides for good.
template <typename T>
class Channel {
 public:
  explicit Channel(std::size_t capacity) : capacity_(capacity) {}
  bool Push(T value) {
    std::unique_lock lock(mutex_);
    not_full_.wait(lock, [&] { return items_.size() < capacity_ || aborted_; });
    if (aborted_) return false;
    items_.push_back(std::move(value));
    not_empty_.notify_one();
    return true;
  }
  std::optional<T> Pop() {
    std::unique_lock lock(mutex_);
    not_empty_.wait(lock, [&] { return !items_.empty() || closed_ || aborted_; });
    if (aborted_ || items_.empty()) return std::nullopt;
    T value = std::move(items_.front());
    items_.pop_front();
    not_full_.notify_one();
    return value;
  }
  void Close() {
    std::lock_guard lock(mutex_);
    closed_ = true;
    not_empty_.notify_all();
  }
  void Abort() {
    std::lock_guard lock(mutex_);
    aborted_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

 private:
  std::size_t capacity_;
  std::mutex mutex_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> items_;
  bool closed_ = false, aborted_ = false;
};

// The renderer the options ask for; records which one it is.
std::unique_ptr<render::Renderer> CreateRenderer(const RenderJobOptions& options,
                                                 RenderJobResult& result) {
  render::RendererOptions renderer_options;
  renderer_options.width = options.width;
  renderer_options.height = options.height;
  renderer_options.msaa = options.msaa;
  renderer_options.backend = options.backend;
  if (std::string error = renderer_options.Check(); !error.empty())
    throw std::invalid_argument(error);
  std::unique_ptr<render::Renderer> renderer = render::Renderer::Create(renderer_options);
  result.backend = renderer->backend() + " (" + renderer->gl_renderer() + ")";
  return renderer;
}

// The audio stream to mux, or nothing (with a notice why) when the source has none.
struct Sound {
  std::optional<video::AudioStream> stream;
  std::string notice;
};

// The sound probed (ffprobe, about 0.1 s) on a thread of its own, while the job starts its
// renderer and avatar. The future is waited for by the destructor of a SoundProbe however the
// job ends.
class SoundProbe {
 public:
  explicit SoundProbe(const std::filesystem::path& audio)
      : future_(std::async(std::launch::async, [audio] {
          Sound sound;
          if (audio.empty()) return sound;
          sound.stream = video::ProbeAudio(audio);
          if (!sound.stream) sound.notice = audio.string() + " has no audio: the video is silent";
          return sound;
        })) {}
  SoundProbe(const SoundProbe&) = delete;
  SoundProbe& operator=(const SoundProbe&) = delete;
  ~SoundProbe() {
    if (future_.valid()) future_.wait();
  }
  // Waits for the probe (once); rethrows what it threw.
  Sound Get() { return future_.get(); }

 private:
  std::future<Sound> future_;
};

// Where the sound starts for a first frame at `first_frame_s` of the source with the sound
// `offset_s` later: cut from the source's sound, or silence first when that is before its start.
void SetSoundStart(video::EncoderOptions& e, double first_frame_s, double offset_s) {
  const double start = first_frame_s - offset_s;
  e.audio_start_s = std::max(0.0, start);
  e.audio_delay_s = start < 0 ? -start : 0.0;
  if (first_frame_s < 0 && offset_s == 0) e.audio_delay_s = 0.0;  // as before: no lead-in
}

}  // namespace

int SpeakerWidthBeside(int speaker_width, int speaker_height, int height) {
  const int w = static_cast<int>(std::lround(double(speaker_width) * height / speaker_height));
  return w + w % 2;
}

Image SideBySide(const Image& speaker, const Image& avatar) {
  const int h = avatar.height();
  const int w = SpeakerWidthBeside(speaker.width(), speaker.height(), h);
  Image out(w + avatar.width(), h, 3);
  cv::Mat canvas = video::AsMat(out);
  cv::resize(video::AsMat(speaker), canvas(cv::Rect(0, 0, w, h)), cv::Size(w, h), 0, 0,
             cv::INTER_AREA);
  video::AsMat(avatar).copyTo(canvas(cv::Rect(w, 0, avatar.width(), h)));
  return out;
}

double TrackFps(const std::vector<articulatory::ParamsRecord>& track) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < track.size(); ++i) {
    const double step = track[i].timestamp_s - track[i - 1].timestamp_s;
    if (step > 0) steps.push_back(step);
  }
  if (steps.empty()) return 25.0;
  return 1.0 / Median(std::move(steps));
}

RenderJobResult RenderAvatarVideo(const std::vector<articulatory::ParamsRecord>& track,
                                  const fs::path& output, const RenderJobOptions& options) {
  if (std::none_of(track.begin(), track.end(), [](const auto& r) { return r.success; }))
    throw std::runtime_error("no frame of the track has a face: nothing to animate");
  RenderJobOptions job = options;
  job.fps = options.fps > 0 ? options.fps : TrackFps(track);
  std::optional<SpeakerFraming> framing;
  if (options.frame_like_speaker) {
    if (options.scene.view != View::kFront)
      throw std::invalid_argument("framing like the speaker needs the front view");
    if (options.source.empty())
      throw std::invalid_argument("framing like the speaker needs the speaker's video");
    video::SourceOptions source;
    source.path = options.source.string();
    const video::StreamInfo info = video::VideoSource::Open(source)->Info();
    framing = FramingOfTrack(track, info.width, info.height);
    if (!framing)
      throw std::runtime_error(
          "framing like the speaker: the track has no landmarks (a table "
          "written with --landmarks none?)");
    job.width = info.width - info.width % 2;
    job.height = info.height - info.height % 2;
  }
  std::string likeness;
  if (options.likeness) {
    const std::optional<avatar::SpeakerLandmarks> rest =
        avatar::SpeakerClosedRest(track, options.mapping);
    if (!rest)
      throw std::runtime_error(
          "--likeness: the track has too few frames with landmarks for the speaker's rest (20)");
    job.avatar = WithLikeness(options.avatar, rest->rest(), &likeness);
  }
  const std::vector<FaceState> states = avatar::FaceStatesForTrack(
      track, options.mapping, options.manipulations, options.aperture, job.avatar.retarget.get());
  if (options.face_state)
    for (std::size_t i = 0; i < track.size(); ++i) options.face_state(track[i], states[i]);
  RenderJobResult result =
      RenderFaceStates(states, track.front().timestamp_s, output, job, framing);
  result.likeness = likeness;
  return result;
}

RenderJobResult RenderFaceStates(const std::vector<FaceState>& states, double first_timestamp_s,
                                 const fs::path& output, const RenderJobOptions& options,
                                 const std::optional<SpeakerFraming>& framing) {
  const auto start = Clock::now();
  if (states.empty()) throw std::runtime_error("no frames to render");
  if (!(options.fps > 0)) throw std::invalid_argument("RenderFaceStates needs options.fps");
  RenderJobResult result;
  result.fps = options.fps;
  result.frames = static_cast<int>(states.size());

  // Everything that can fail before the work: the audio source, the speaker video, the
  // renderer, the output file. The sound is probed (ffprobe, about 0.1 s) while the render
  // thread makes its avatar and draws the first frames; the encoder starts once it is known.
  SoundProbe probe(options.audio);
  std::unique_ptr<video::VideoSource> speaker;
  int out_width = options.width;
  if (options.side_by_side) {
    if (options.source.empty()) throw std::runtime_error("--side-by-side needs the source video");
    video::SourceOptions source;
    source.path = options.source.string();
    source.resample_fps = options.fps;
    speaker = std::make_unique<video::PrefetchingSource>(video::VideoSource::Open(source));
    const video::StreamInfo& info = speaker->Info();
    out_width += SpeakerWidthBeside(info.width, info.height, options.height);
  }
  std::unique_ptr<render::Renderer> renderer = CreateRenderer(options, result);
  if (!output.parent_path().empty()) fs::create_directories(output.parent_path());

  // render thread -> encode thread (this one): the avatar's picture and the speaker's frame
  // beside it, put together (and antialiased) here, where the encoder leaves time to spare. Room
  // for the frames drawn while the sound is probed.
  struct Rendered {
    Image avatar, speaker;
  };
  Channel<Rendered> frames(8);
  std::exception_ptr render_error;
  double render_busy = 0.0;
  std::thread render_thread([&] {
    try {
      const std::unique_ptr<AvatarRig> rig = AvatarRig::Create(options.avatar);
      // Framed like the speaker: the view's own camera moved once, and every scene built for it.
      SceneOptions scene_options = options.scene;
      if (framing) {
        const auto corners = rig->RestOuterEyeCorners();
        if (!corners)
          throw std::runtime_error(options.avatar.name +
                                   " has no landmarks: it cannot be framed like the speaker");
        const render::Camera own =
            rig->Pose(states.front(), options.scene, options.width, options.height).camera;
        scene_options.camera =
            FrameLike(own, corners->first, corners->second, *framing, options.height);
      }
      Frame source_frame;
      for (const FaceState& state : states) {
        if (options.cancelled && options.cancelled()) break;
        const auto t0 = Clock::now();
        render::Scene scene = rig->Pose(state, scene_options, options.width, options.height);
        Rendered rendered{renderer->Render(scene), {}};
        render_busy += Since(t0);
        if (speaker) {
          // A source shorter than the track (it should not be) repeats its last frame.
          if (speaker->Read(&source_frame) || !source_frame.image.empty())
            rendered.speaker = source_frame.image;
          else
            throw std::runtime_error(options.source.string() + ": no frames to show");
        }
        if (!frames.Push(std::move(rendered))) break;
      }
    } catch (...) {
      render_error = std::current_exception();
      frames.Abort();
      return;
    }
    frames.Close();
  });

  // One ffmpeg pass encodes the frames and muxes the sound; the first frame is at
  // first_timestamp_s, so the audio starts there too.
  std::unique_ptr<video::FfmpegEncoder> writer;
  bool with_sound = false;
  try {
    const Sound sound = probe.Get();
    const std::optional<video::AudioStream>& audio = sound.stream;
    result.audio_notice = sound.notice;
    with_sound = audio.has_value();
    video::EncoderOptions encoder_options;
    encoder_options.width = out_width;
    encoder_options.height = options.height;
    encoder_options.fps = result.fps;
    if (audio) {
      encoder_options.audio = options.audio;
      encoder_options.audio_codec = audio->codec;
      SetSoundStart(encoder_options, first_timestamp_s, options.audio_offset_s);
      // A sound that ends before the last frame (or of unknown length) is padded with silence
      // to the video's end; the video keeps every frame. Said when it is short by a tenth of a
      // second or more (GRID's own sound ends 0.05 s early).
      const double video_s = static_cast<double>(states.size()) / result.fps;
      const double sound_s =
          audio->duration_s - encoder_options.audio_start_s + encoder_options.audio_delay_s;
      encoder_options.pad_audio = !(audio->duration_s > 0) || sound_s < video_s - 0.5 / result.fps;
      if (audio->duration_s > 0 && sound_s < video_s - 0.1) {
        char notice[256];
        std::snprintf(notice, sizeof notice,
                      "the sound of %s ends %.2f s before the video (%.2f of %.2f s): padded "
                      "with silence",
                      options.audio.string().c_str(), video_s - std::max(0.0, sound_s),
                      std::max(0.0, sound_s), video_s);
        result.audio_notice = notice;
      }
    }
    writer = std::make_unique<video::FfmpegEncoder>(output, encoder_options);
  } catch (...) {
    frames.Abort();
    render_thread.join();
    throw;
  }

  int written = 0;
  double encode_busy = 0.0;
  std::exception_ptr encode_error;
  try {
    while (std::optional<Rendered> rendered = frames.Pop()) {
      const auto t0 = Clock::now();
      if (options.msaa == 0 && options.fxaa) render::Fxaa(rendered->avatar);
      writer->Write(rendered->speaker.empty() ? rendered->avatar
                                              : SideBySide(rendered->speaker, rendered->avatar));
      encode_busy += Since(t0);
      ++written;
      if (options.progress) options.progress(written, result.frames);
    }
  } catch (...) {
    encode_error = std::current_exception();
    frames.Abort();
  }
  render_thread.join();
  if (render_error) std::rethrow_exception(render_error);
  if (encode_error) std::rethrow_exception(encode_error);
  if (written != result.frames) throw std::runtime_error("interrupted; nothing written");
  writer->Commit();
  writer.reset();
  result.render_seconds = render_busy;
  result.encode_seconds = encode_busy;

  result.audio = with_sound;
  result.seconds = Since(start);
  return result;
}

RenderJobResult RenderAvatarStream(const ParamsProducer& produce, double fps,
                                   const fs::path& output, const RenderJobOptions& options) {
  const auto start = Clock::now();
  RenderJobResult result;
  result.fps = fps > 0 ? fps : 25.0;
  SoundProbe probe(options.audio);
  std::unique_ptr<render::Renderer> renderer = CreateRenderer(options, result);
  if (!output.parent_path().empty()) fs::create_directories(output.parent_path());

  // producer thread -> render thread -> encoder (this thread).
  Channel<StreamItem> items(4);
  // The avatar's picture, the speaker's frame (side by side) and the time: antialiased and put
  // together in the encoder's thread, as RenderFaceStates does.
  struct StreamFrame {
    Image avatar, speaker;
    double timestamp_s = 0.0;
  };
  Channel<StreamFrame> frames(4);
  std::exception_ptr produce_error, render_error;
  int faces = 0;
  std::thread producer([&] {
    try {
      produce([&](StreamItem item) {
        if (options.cancelled && options.cancelled()) return false;
        return items.Push(std::move(item));
      });
    } catch (...) {
      produce_error = std::current_exception();
      items.Abort();
      frames.Abort();
      return;
    }
    items.Close();
  });
  double render_busy = 0.0;
  std::thread render_thread([&] {
    try {
      const std::unique_ptr<AvatarRig> rig = AvatarRig::Create(options.avatar);
      avatar::FaceStateStream stream(options.mapping, options.manipulations,
                                     options.aperture.value_or(avatar::LipAperture::Generic()),
                                     options.avatar.retarget.get());
      while (std::optional<StreamItem> item = items.Pop()) {
        const auto t0 = Clock::now();
        faces += item->record.success;
        const FaceState state = stream.Next(item->record);
        if (options.face_state) options.face_state(item->record, state);
        Image image =
            renderer->Render(rig->Pose(state, options.scene, options.width, options.height));
        render_busy += Since(t0);
        StreamFrame frame{std::move(image), {}, item->record.timestamp_s};
        if (options.side_by_side) frame.speaker = std::move(item->frame);
        if (!frames.Push(std::move(frame))) break;
      }
    } catch (...) {
      render_error = std::current_exception();
      items.Abort();
      frames.Abort();
      return;
    }
    frames.Close();
  });

  std::unique_ptr<video::FfmpegEncoder> writer;
  std::optional<video::AudioStream> audio;
  std::exception_ptr encode_error;
  double encode_busy = 0.0;
  try {
    while (std::optional<StreamFrame> frame = frames.Pop()) {
      const auto t_frame = Clock::now();
      if (options.msaa == 0 && options.fxaa) render::Fxaa(frame->avatar);
      const Image image = frame->speaker.empty() ? std::move(frame->avatar)
                                                 : SideBySide(frame->speaker, frame->avatar);
      encode_busy += Since(t_frame);
      if (!writer) {
        const Sound sound = probe.Get();
        audio = sound.stream;
        result.audio_notice = sound.notice;
        // The first frame's time is where the sound starts.
        video::EncoderOptions encoder_options;
        encoder_options.width = image.width();
        encoder_options.height = image.height();
        encoder_options.fps = result.fps;
        if (audio) {
          encoder_options.audio = options.audio;
          encoder_options.audio_codec = audio->codec;
          SetSoundStart(encoder_options, frame->timestamp_s, options.audio_offset_s);
          // Delayed, the sound may end before the picture.
          encoder_options.pad_audio = options.audio_offset_s > 0;
        }
        writer = std::make_unique<video::FfmpegEncoder>(output, encoder_options);
      }
      const auto t0 = Clock::now();
      writer->Write(image);
      encode_busy += Since(t0);
      ++result.frames;
      if (options.progress) options.progress(result.frames, -1);
    }
  } catch (...) {
    encode_error = std::current_exception();
    items.Abort();
    frames.Abort();
  }
  producer.join();
  render_thread.join();
  if (produce_error) std::rethrow_exception(produce_error);
  if (render_error) std::rethrow_exception(render_error);
  if (encode_error) std::rethrow_exception(encode_error);
  if (options.cancelled && options.cancelled())
    throw std::runtime_error("interrupted; nothing written");
  if (!writer || faces == 0)
    throw std::runtime_error("no frame of the input has a face: nothing to animate");
  writer->Commit();
  result.audio = audio.has_value();
  result.render_seconds = render_busy;
  result.encode_seconds = encode_busy;
  result.seconds = Since(start);
  return result;
}

}  // namespace avp::puppet

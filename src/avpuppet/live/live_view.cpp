#include "avpuppet/live/live_view.h"

#include <atomic>
#include <condition_variable>
#include <exception>
#include <future>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

#include "avpuppet/live/window.h"
#include "avpuppet/puppet/render_job.h"
#include "avpuppet/render/fxaa.h"
#include "avpuppet/render/renderer.h"
#include "avpuppet/video/ffmpeg_encoder.h"
#include "avpuppet/video/ffprobe.h"
#include "avpuppet/video/video_writer.h"

namespace avp::live {

struct LiveView::Impl {
  ViewOptions options;
  std::mutex mutex;
  std::condition_variable wake;
  std::condition_variable taken;  // the pending frame was taken, or the thread has ended
  std::optional<ViewFrame> pending;
  bool ended = false;
  bool stop = false;
  bool commit = false;
  std::exception_ptr error;  // from the thread, rethrown once by Post or Finish
  std::atomic<bool> quit{false};
  std::string window_error;
  ViewResult result;
  std::thread thread;

  // The view thread's own.
  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<puppet::AvatarRig> rig;
  std::optional<Window> window;
  std::unique_ptr<video::FfmpegEncoder> recording;
  long long recorded_index = -1;  // the last input frame index in the recording
  Image last_picture;

  // The picture's size: the avatar's, with the speaker beside it as puppet::SideBySide puts it.
  std::pair<int, int> PictureSize() const;
  void Start(std::promise<void>& ready);
  void Loop();
  void Draw(ViewFrame& frame);
};

std::pair<int, int> LiveView::Impl::PictureSize() const {
  if (!options.side_by_side) return {options.width, options.height};
  if (options.speaker_width <= 0 || options.speaker_height <= 0)
    throw std::invalid_argument("side by side needs the speaker's frame size");
  return {
      puppet::SpeakerWidthBeside(options.speaker_width, options.speaker_height, options.height) +
          options.width,
      options.height};
}

void LiveView::Impl::Start(std::promise<void>& ready) {
  try {
    render::RendererOptions r;
    r.width = options.width;
    r.height = options.height;
    r.msaa = 0;
    r.backend = options.backend;
    if (std::string reason = r.Check(); !reason.empty()) throw std::invalid_argument(reason);
    renderer = render::Renderer::Create(r);
    result.backend = renderer->backend() + " (" + renderer->gl_renderer() + ")";
    rig = puppet::AvatarRig::Create(options.avatar);
    const auto [width, height] = PictureSize();
    if (options.window) {
      try {
        window.emplace("avpuppet live", width, height);
      } catch (const std::runtime_error& e) {
        window_error = e.what();
      }
    }
    if (!options.record.empty()) {
      video::EncoderOptions e;
      e.width = width;
      e.height = height;
      e.fps = options.fps;
      e.own_process_group = true;  // Ctrl-C completes the recording
      if (!options.audio.empty()) {
        if (const std::optional<video::AudioStream> sound = video::ProbeAudio(options.audio)) {
          e.audio = options.audio;
          e.audio_codec = sound->codec;
          e.pad_audio = true;  // a stop before the end of the sound cuts it there
        }
      }
      recording = std::make_unique<video::FfmpegEncoder>(options.record, e);
    }
    ready.set_value();
  } catch (...) {
    ready.set_exception(std::current_exception());
    return;
  }
  Loop();
}

void LiveView::Impl::Draw(ViewFrame& frame) {
  Image picture =
      renderer->Render(rig->Pose(frame.state, options.scene, options.width, options.height));
  if (options.fxaa) render::Fxaa(picture);
  if (options.side_by_side) {
    if (frame.speaker.empty())
      throw std::invalid_argument("side by side needs the speaker's frame");
    picture = puppet::SideBySide(options.show_landmarks
                                     ? video::DrawTrackOverlay(frame.speaker, frame.tracked)
                                     : frame.speaker,
                                 picture);
  }
  if (window) window->Show(picture);
  const double shown_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - frame.captured).count();
  if (recording) {
    // The frames that were not drawn hold the last picture (the first: this one).
    const Image& fill = last_picture.empty() ? picture : last_picture;
    for (long long i = recorded_index + 1; i < frame.index; ++i) recording->Write(fill);
    recording->Write(picture);
    recorded_index = frame.index;
  }
  last_picture = std::move(picture);
  const std::lock_guard<std::mutex> lock(mutex);
  ++result.drawn;
  result.capture_to_shown_ms.push_back(shown_ms);
}

void LiveView::Impl::Loop() {
  try {
    for (;;) {
      std::optional<ViewFrame> frame;
      {
        std::unique_lock<std::mutex> lock(mutex);
        // Wakes at least every 10 ms to handle the window's events.
        wake.wait_for(lock, std::chrono::milliseconds(10), [&] { return stop || pending; });
        if (pending) {
          frame = std::move(pending);
          pending.reset();
          taken.notify_one();
        } else if (stop) {
          break;
        }
      }
      if (window && window->QuitRequested()) quit = true;
      if (frame) Draw(*frame);
    }
    const bool keep = [&] {
      const std::lock_guard<std::mutex> lock(mutex);
      return commit;
    }();
    if (recording && keep) {
      recording->Commit();
      result.recorded = true;
    }
  } catch (...) {
    const std::lock_guard<std::mutex> lock(mutex);
    error = std::current_exception();
  }
  {
    const std::lock_guard<std::mutex> lock(mutex);
    ended = true;
  }
  taken.notify_all();
  recording.reset();  // uncommitted: removed
  window.reset();
  rig.reset();
  renderer.reset();
}

LiveView::LiveView(const ViewOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  if (!options.record.empty())
    if (const std::string error = video::CheckVideoOutputName(options.record); !error.empty())
      throw std::invalid_argument(error);
  std::promise<void> ready;
  std::future<void> started = ready.get_future();
  impl_->thread = std::thread([this, &ready] { impl_->Start(ready); });
  try {
    started.get();
  } catch (...) {
    impl_->thread.join();
    throw;
  }
}

LiveView::~LiveView() {
  if (!impl_->thread.joinable()) return;
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stop = true;
    impl_->commit = false;
  }
  impl_->wake.notify_one();
  impl_->thread.join();
}

void LiveView::Post(ViewFrame frame) {
  {
    std::unique_lock<std::mutex> lock(impl_->mutex);
    if (impl_->options.every_frame)
      impl_->taken.wait(lock, [&] { return !impl_->pending || impl_->ended; });
    if (impl_->error) std::rethrow_exception(std::exchange(impl_->error, nullptr));
    if (impl_->pending) ++impl_->result.skipped;
    impl_->pending = std::move(frame);
  }
  impl_->wake.notify_one();
}

bool LiveView::QuitRequested() const { return impl_->quit; }

const std::string& LiveView::window_error() const { return impl_->window_error; }

ViewResult LiveView::Finish(bool commit) {
  {
    const std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stop = true;
    impl_->commit = commit;
  }
  impl_->wake.notify_one();
  impl_->thread.join();
  if (impl_->error) std::rethrow_exception(std::exchange(impl_->error, nullptr));
  ViewResult result = std::move(impl_->result);
  result.window_error = impl_->window_error;
  result.quit = impl_->quit;
  return result;
}

}  // namespace avp::live

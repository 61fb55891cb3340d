// avpuppet stimuli: the speech-in-noise stimuli of the perception experiment (paper section
// 4.1.2) from a list of recordings; see stimuli/stimuli_job.h.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <tuple>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/articulatory/model_file.h"
#include "avpuppet/cli/avatar_flags.h"
#include "avpuppet/cli/commands.h"
#include "avpuppet/cli/model_flags.h"
#include "avpuppet/cli/tracking_flags.h"
#include "avpuppet/stimuli/stimuli_job.h"

namespace avp::cli {
namespace {

struct StimuliFlags {
  std::string list;
  std::string output;
  std::string snr = "clear,-6,-12,-18";
  double before_ms = 400;
  double after_ms = 400;
  std::uint64_t seed = 1;
  double peak_dbfs = -1.0;
  double pre_emphasis = 0.97;
  int audio_kbps = 256;
  ModelFlags model;
  std::string appearance;
  std::string size = "720x576";
  std::string view = "front";
  std::string avatar;
  bool plain_face = false;
  std::string framing = "speaker";
  std::string backend = "auto";
  ManipulationFlags manipulations;
  std::string audio_offset;  // "40ms", "-0.04s"
  bool params_out = false;
  bool quiet = false;
  TrackingFlags tracking;
};

int RunStimuli(const StimuliFlags& f) {
  stimuli::StimuliOptions o;
  o.snrs = ParseSnrList(f.snr);
  o.before_s = f.before_ms / 1000.0;
  o.after_s = f.after_ms / 1000.0;
  o.seed = f.seed;
  o.peak_limit = std::pow(10.0, f.peak_dbfs / 20.0);
  o.segment.pre_emphasis = f.pre_emphasis;
  o.audio.audio_bitrate = f.audio_kbps * 1000;
  o.tracking = f.tracking.ToOptions();
  o.avatar.manipulations = f.manipulations.ToManipulations();
  o.audio_offset_s = AudioOffsetSeconds(f.audio_offset);
  o.write_params = f.params_out;
  std::tie(o.avatar.width, o.avatar.height) = ParseFrameSize(f.size, "--avatar-size");
  o.avatar.scene.view = puppet::ParseView(f.view);
  o.avatar.backend = f.backend;
  o.avatar.avatar = ChooseAvatar(f.avatar, f.plain_face);
  o.frame_like_speaker = f.framing == "speaker";
  const ModelChoice choice = f.model.Load();
  std::optional<appearance::AppearanceModel> looks;
  if (!f.appearance.empty()) looks = appearance::LoadAppearanceModel(f.appearance);
  o.model = choice.speaker_model();
  o.prior = choice.calibration();
  o.appearance = looks ? &*looks : nullptr;
  if (std::string error = o.Check(); !error.empty()) throw std::invalid_argument(error);
  PassLines lines("stimuli", f.quiet);
  o.log = lines.Log();
  if (const std::string applied = DescribeManipulations(o.avatar.manipulations, o.audio_offset_s);
      !f.quiet && applied != "none")
    o.log("manipulations: " + applied);
  o.progress = lines.Passes();

  const stimuli::StimuliResult r = stimuli::MakeStimuli(f.list, f.output, o);
  lines.Finish();
  // After the job, so that an error stays the only line.
  if (!o.avatar.avatar.notice.empty())
    std::fprintf(stderr, "avpuppet: notice: %s\n", o.avatar.avatar.notice.c_str());
  double min_speech = 1e9, max_speech = 0.0;
  for (const stimuli::ItemResult& item : r.items) {
    const double speech = item.segmentation.offset_s - item.segmentation.onset_s;
    min_speech = std::min(min_speech, speech);
    max_speech = std::max(max_speech, speech);
  }
  std::printf(
      "wrote %s: %d videos (%zu recordings x %zu SNRs x 4 modalities), speech %.2f-%.2f s, "
      "speech level %.1f dBFS RMS in every file, manifest.csv%s and stimuli.json; %.1f s\n",
      f.output.c_str(), r.files, r.items.size(), o.snrs.size(), min_speech, max_speech,
      r.speech_rms_dbfs, o.write_params ? ", ITEM_params.csv per item" : "", r.seconds);
  return 0;
}

}  // namespace

Command RegisterStimuli(CLI::App& app) {
  auto f = std::make_shared<StimuliFlags>();
  CLI::App* c = app.add_subcommand(
      "stimuli",
      "Speech-in-noise stimuli from recordings: segmented, noise at each SNR, human and avatar, "
      "auditory-only and auditory-visual (MP4s + manifest.csv)");
  c->add_option("list", f->list,
                "CSV with columns video,consonant,vowel,item[,speaker]; video relative to the "
                "CSV's folder")
      ->required();
  c->add_option("-o,--output", f->output, "Folder to create (must not exist or be empty)")
      ->required();
  c->add_option("--snr", f->snr, "Noise conditions: 'clear' and SNRs in dB on the speech part")
      ->capture_default_str();
  c->add_option("--before", f->before_ms, "Kept before the speech onset, ms")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--after", f->after_ms, "Kept after the speech offset, ms")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--seed", f->seed, "Noise seed (each item and SNR gets its own stream)")
      ->capture_default_str();
  c->add_option("--peak", f->peak_dbfs,
                "No sample of any file above this, dBFS (sets the common speech level)")
      ->check(CLI::Range(-40.0, 0.0))
      ->capture_default_str();
  c->add_option("--pre-emphasis", f->pre_emphasis,
                "Segmentation: y[n] = x[n] - a x[n-1] before the energy (0: off; for a hiss "
                "floor)")
      ->check(CLI::Range(0.0, 0.99))
      ->capture_default_str();
  c->add_option("--audio-kbps", f->audio_kbps, "AAC bit rate of the outputs, kbit/s")
      ->check(CLI::Range(64, 512))
      ->capture_default_str();
  f->model.Add(*c, "one model per speaker, calibrated on all their recordings");
  c->add_option("--appearance", f->appearance,
                "Appearance model from 'avpuppet train-appearance' (eyelids, tongue)");
  c->add_option("--avatar-size", f->size,
                "Avatar video size WIDTHxHEIGHT; framed like the speaker, the height of both the "
                "human and the avatar videos (the width follows the speaker video's aspect)")
      ->capture_default_str();
  c->add_option("--framing", f->framing,
                "speaker: HAV and AAV alike (the human video scaled to --avatar-size's height, "
                "the avatar's eyes where the speaker's are, front view); own: the human video at "
                "its size, the avatar at --avatar-size with its own camera")
      ->capture_default_str()
      ->check(CLI::IsMember({"speaker", "own"}));
  c->add_option("--view", f->view, "Avatar view: front, side, or xray")->capture_default_str();
  AddAvatarChoice(*c, &f->avatar, &f->plain_face);
  f->manipulations.Add(*c);
  AddAudioOffset(*c, &f->audio_offset);
  c->add_flag("--params-out", f->params_out,
              "Also write DIR/ITEM_params.csv per item: the AAV clips' frames, the measured "
              "parameters (measured_jaw1, ...) beside what the avatar was driven with after the "
              "manipulations (driven_jaw1, ...)");
  c->add_option("--backend", f->backend, "Renderer: auto (EGL, then OSMesa), egl, osmesa")
      ->capture_default_str();
  c->add_flag("-q,--quiet", f->quiet, "No progress on stderr");
  f->tracking.Add(*c);
  return [f] { return RunStimuli(*f); };
}

}  // namespace avp::cli

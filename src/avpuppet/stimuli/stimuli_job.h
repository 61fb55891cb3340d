// `avpuppet stimuli` as a library call: the speech-in-noise stimuli of the paper's perception
// experiment (section 4.1.2) from a list of recordings.
//
// Per recording: decode the sound (mono, its own sample rate), find the speech onset and offset
// (segmentation.h), keep a margin before and after, cut at the video frames that cover that
// interval, and for each SNR add white noise whose SNR is measured on the speech part alone
// (noise.h). Every file gets the same speech level (RMS of the speech part): the loudest at
// which no mixture of the whole set exceeds the peak limit, so loudness differs neither between
// items nor between SNRs, and nothing clips. Each recording's gain (speech and noise alike, the
// SNR kept) is reported. Four videos per SNR, all
// with the same sound: HAV (the human cut), AAV (the avatar driven by the cut, tracked and
// fitted as `avpuppet puppet` does), HAO and AAO (a still rest image of the human / the avatar:
// the frame of the leading margin where the lips are most closed).
//
// An audio offset shifts the sound of every file against its picture as `puppet --audio-offset`
// does: the files' sound at picture time t is the recording's at t - offset (silence where the
// recording has none), the picture cut unchanged, the noise over the whole file. The speech
// must stay within the file: an offset larger than the margin it eats into is an error.
//
// Output folder: <item>_<modality>_<clear|snr-6>.mp4, manifest.csv (the issue 7 manifest:
// file,item,consonant,vowel,modality,snr_db,speaker, then width,height,framing,audio_offset_ms
// of each file), stimuli.json (segmentation, measured SNR, gains, seeds) and, with
// write_params, <item>_params.csv per item: the AAV clips' frames, measured beside driven
// (articulatory/params_table.h, DrivenColumns::kBesideMeasured). Assembled under a temporary
// name and renamed when complete.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "avpuppet/appearance/appearance_model.h"
#include "avpuppet/articulatory/articulatory_model.h"
#include "avpuppet/articulatory/generic_prior.h"
#include "avpuppet/core/conditions.h"
#include "avpuppet/core/pass_progress.h"
#include "avpuppet/puppet/render_job.h"
#include "avpuppet/stimuli/segmentation.h"
#include "avpuppet/stimuli/stimulus_list.h"
#include "avpuppet/tracking/track_video.h"
#include "avpuppet/video/audio_io.h"

namespace avp::stimuli {

struct StimuliOptions {
  std::vector<Snr> snrs = {std::nullopt, -6.0, -12.0, -18.0};  // Clear and dB, as in the paper
  double before_s = 0.400;                                     // kept before the onset, seconds
  double after_s = 0.400;                                      // kept after the offset, seconds
  std::uint64_t seed = 1;  // noise; each (item, SNR) gets its own stream (NoiseSeed)
  // The noise is white up to this frequency (at most 0.45 x the sample rate): the AAC encoder
  // keeps about 21 kHz of a 44.1 kHz file, and white noise up to Nyquist would lose 0.16 dB
  // in it, raising the SNR by as much.
  double noise_bandwidth_hz = 20000.0;
  double peak_limit = 0.891;  // |sample| <= this in every file (-1 dBFS: room for AAC overshoot)
  SegmentOptions segment;
  video::MuxOptions audio;  // AAC settings of the outputs
  std::string x264_preset = "veryfast";
  int crf = 18;
  tracking::TrackingOptions tracking;
  // Null: one model per speaker (the `speaker` column), calibrated on all their recordings.
  const articulatory::ArticulatoryModel* model = nullptr;
  articulatory::PriorChoice prior;  // how those models use a generic prior (generic_prior.h)
  const appearance::AppearanceModel* appearance = nullptr;
  // Size, view, mapping, manipulations, backend (audio, source and audio_offset_s unused).
  puppet::RenderJobOptions avatar;
  // The sound of every file against its picture, seconds: positive later (the picture leads),
  // negative earlier.
  double audio_offset_s = 0.0;
  // <item>_params.csv: the measured parameters of the cut's frames beside those the avatar was
  // driven with (after avatar.manipulations), frames numbered from the clip's start.
  bool write_params = false;
  // HAV and AAV framed alike (the front view): the human video scaled to avatar.height (its
  // aspect kept, the width made even) and the avatar rendered at that size with its camera
  // placed so that its outer eye corners fall where the speaker's are on average
  // (puppet/framing.h). False: the human video at its own size, the avatar at avatar.width x
  // avatar.height with its own camera. Other views always use their own camera.
  bool frame_like_speaker = true;
  bool keep_signals = false;  // keep the speech and noise of every condition in the result
  std::function<void(const std::string&)> log;
  // Every pass over frames: tracking each recording, decoding its cut again (when tracked for
  // the speaker's model), encoding the human videos and rendering the avatar's.
  PassProgress progress;

  // Empty if valid, else a one-line reason.
  std::string Check() const;
};

struct ConditionResult {
  Snr snr;
  std::uint64_t seed = 0;            // NoiseSeed(options.seed, item, SnrName(snr)); 0 for Clear
  double measured_snr_db = 0.0;      // speech part, from the signals before encoding; NaN for Clear
  double peak = 0.0;                 // largest |sample| of the output mixture
  std::vector<float> speech, noise;  // after the gain, only with keep_signals
  std::vector<std::string> files;    // relative to the output folder: HAV, AAV, HAO, AAO
};

struct ItemResult {
  Recording recording;
  int sample_rate = 0;
  double fps = 0.0;
  Segmentation segmentation;  // times from the start of the recording
  int first_frame = 0;        // the cut: frames [first_frame, first_frame + frame_count)
  int frame_count = 0;
  std::int64_t first_sample = 0;  // under the cut's frames: samples [first_sample, + sample_count)
  std::int64_t sample_count = 0;
  // The files' sound is the recording's shifted by this (options.audio_offset_s): its sample k
  // is the recording's first_sample + k - offset_samples, silence outside the recording.
  std::int64_t offset_samples = 0;
  std::int64_t speech_first = 0;  // speech part within the files' sound: [speech_first, last)
  std::int64_t speech_last = 0;
  int rest_frame = 0;             // of the recording
  double rest_lip_opening = 0.0;  // inner-lip gap / inter-ocular distance at the rest frame
  double gain = 1.0;              // applied to speech and noise alike (sets the common level)
  double noise_bandwidth = 0.5;   // of the noise, a fraction of the sample rate
  // The videos' size (HAV and HAO, AAV and AAO), and how the avatar was framed: "speaker" (like
  // the speaker, at the same size as the human videos) or "own" (its own camera).
  int human_width = 0, human_height = 0, avatar_width = 0, avatar_height = 0;
  std::string framing;
  std::string params_file;  // <item>_params.csv with write_params, else empty
  std::vector<ConditionResult> conditions;
  double cut_start_s() const { return first_frame / fps; }
  double cut_end_s() const { return (first_frame + frame_count) / fps; }
};

struct StimuliResult {
  std::vector<ItemResult> items;
  int files = 0;                 // videos written
  double speech_rms_dbfs = 0.0;  // the speech part's level in every file
  double seconds = 0.0;
};

// Checks every row first (the video exists and has sound) and refuses an `output` folder that
// exists and is not empty, then writes it. Throws std::runtime_error (one line, naming the CSV
// line for a bad recording); no output folder is left then.
StimuliResult MakeStimuli(const std::filesystem::path& list, const std::filesystem::path& output,
                          const StimuliOptions& options);

// The audio part of one recording alone (decode, align to the video clock, segment); the
// whole-corpus segmentation checks use it. Throws like MakeStimuli.
struct RecordingAudio {
  video::AudioTrack track;
  Segmentation segmentation;
};
RecordingAudio AnalyseRecordingAudio(const std::filesystem::path& video,
                                     const SegmentOptions& options = {});

}  // namespace avp::stimuli

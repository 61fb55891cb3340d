// Where the speech is in a recording of one utterance: onset and offset from the short-time
// energy, relative to the recording's own noise floor (paper section 4.1.2: "each word was
// segmented on the acoustic signal").
//
// The frame energies (in dB) of a quiet recording pile up at the noise floor; the floor is a low
// percentile of them and the speech level a high one. A frame is loud above
// floor + on_fraction * (peak - floor) and quiet below floor + off_fraction * (peak - floor)
// (hysteresis; both at least min_*_above_floor_db above the floor). A speech region starts at
// a loud frame, reaches back to where the level first rose above the quiet threshold, and ends
// where it falls below it again. Regions whose loud part is shorter than min_speech_s (clicks,
// lip smacks) are dropped; regions less than max_pause_s apart form one group, and the group
// with the most energy is the utterance (a cough or a bump well apart from it is not). Onset:
// the start of its first region; offset: the end of its last one.
#pragma once

#include <span>
#include <string>

namespace avp::stimuli {

struct SegmentOptions {
  double frame_s = 0.020;  // energy window, seconds
  double hop_s = 0.005;    // window step, seconds
  // y[n] = x[n] - a x[n-1] before the energy: lifts fricatives (/s/, /f/) and weakens the
  // low-frequency rumble and hum that dominate many recordings' noise floor.
  double pre_emphasis = 0.97;
  double floor_percentile = 10.0;  // of the frame energies: the noise floor
  double peak_percentile = 99.0;   // of the frame energies: the speech level
  double on_fraction = 0.40;       // loud threshold, fraction of (peak - floor) in dB
  double off_fraction = 0.20;      // quiet threshold, fraction of (peak - floor) in dB
  double min_on_above_floor_db = 12.0;
  double min_off_above_floor_db = 6.0;
  double min_speech_s = 0.060;         // loud for at least this long to count as speech
  double max_pause_s = 0.500;          // a quieter stretch this short stays inside the utterance
  double min_dynamic_range_db = 15.0;  // peak - floor below this: no speech found

  // Empty if valid, else a one-line reason.
  std::string Check() const;
};

struct Segmentation {
  double onset_s = 0.0;  // from the first sample
  double offset_s = 0.0;
  double floor_db = 0.0;  // frame energy percentiles, dB re full scale
  double peak_db = 0.0;
  double on_threshold_db = 0.0;
  double off_threshold_db = 0.0;
  int regions = 0;  // speech regions merged into [onset, offset]
  int groups = 0;   // groups of regions apart by more than max_pause_s (1: only the utterance)
};

// Throws std::runtime_error when the recording is shorter than a few frames or no speech stands
// out of its noise floor (the message says the measured floor and peak).
Segmentation SegmentSpeech(std::span<const float> samples, int sample_rate,
                           const SegmentOptions& options = {});

}  // namespace avp::stimuli

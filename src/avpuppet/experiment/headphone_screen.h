// The headphone screening of Woods, Siegel, Traer & McDermott (2017), "Headphone screening to
// facilitate web-based auditory experiments", Atten. Percept. Psychophys. 79:2064-2072.
//
// Each trial plays three 200 Hz pure tones in a row; the participant says which was the
// quietest. One tone (the target) is 6 dB below the other two; one of those two louder tones is
// in antiphase between the left and right channels. Over headphones the antiphase tone is as
// loud as the in-phase one and the target is easy to hear; over loudspeakers the two channels
// cancel in the air, the antiphase tone sounds quietest, and loudspeaker listeners pick it.
// Six trials; five or more right passes (the paper's criterion).
//
// The sounds are made here, on the server, so the page never holds the answer: the order of
// the three tones is planned from the participant's seed and kept in the database.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace avp::experiment {

struct HeadphoneScreenOptions {
  int trials = 6;             // the paper's six
  int pass_correct = 5;       // trials right to pass
  double tone_hz = 200.0;     // low enough that antiphase cancels over a wide region of space
  double tone_s = 1.0;        // each tone's duration (seconds), ramps included
  double ramp_s = 0.1;        // raised-cosine onset and offset ramps (seconds)
  double gap_s = 0.5;         // silence between tones (seconds)
  double level_dbfs = -20.0;  // RMS of the two louder tones (dB re full scale, per channel)
  double target_db = -6.0;    // the target's level relative to the louder tones (dB)
  int sample_rate = 44100;    // Hz
};

// One trial: positions 1..3 of the target (the right answer) and of the antiphase tone.
struct HeadphoneTrialPlan {
  int quiet = 1;      // the target, 6 dB down, in phase
  int antiphase = 2;  // the loudspeaker listener's pick
  bool operator==(const HeadphoneTrialPlan&) const = default;
};

// `options.trials` trials in a random order drawn from `seed`: the target and the antiphase
// tone at different positions, each of the six arrangements equally likely.
std::vector<HeadphoneTrialPlan> PlanHeadphoneScreen(std::uint64_t seed,
                                                    const HeadphoneScreenOptions& options = {});

// The trial's sound as a WAV file (16-bit PCM, stereo): three tones separated by gaps.
std::string HeadphoneTrialWav(const HeadphoneTrialPlan& plan,
                              const HeadphoneScreenOptions& options = {});

// The volume calibration sound: `seconds` of white noise, the same in both channels, at the
// louder tones' RMS level, so a comfortable setting for it is one for the screening too.
std::string CalibrationNoiseWav(double seconds = 3.0, const HeadphoneScreenOptions& options = {});

}  // namespace avp::experiment

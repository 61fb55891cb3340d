// The experiment's database (SQLite, WAL): the stimuli and design it was started with, the
// participants with their group, seed and session token, every planned trial, and the answers.
// It is the only state of `experiment serve`: a restarted server carries on from it.
//
// Tables: settings(key, value)  -- "design": the DesignOptions as JSON
//         stimuli(id, file, item, consonant, vowel, modality, snr_db, speaker)
//         participants(id, token, grp, seed, registered_at, consented_at, headphones, browser)
//                                               -- headphones: untested|pending|passed|failed
//         trials(participant, seq, block, block_vowel, trial, stimulus, presentations)
//                                               -- planned at registration; videos sent
//         answers(participant, seq, response, rt_ms, answered_at)        -- NULL response: time-out
//         headphone_trials(participant, trial, quiet, antiphase, response, answered_at)
//                                               -- the screening (headphone_screen.h), planned
//                                                  at registration unless the rule is off
// Registration (participant + whole plan) and each answer (of the screening too) are one
// transaction each; a call returns only after its commit, so what it reports is on disk
// (synchronous=FULL).
//
// Thread safety: every member function may be called from any thread; calls are serialised.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "avpuppet/experiment/design.h"
#include "avpuppet/experiment/headphone_screen.h"
#include "avpuppet/experiment/manifest.h"
#include "avpuppet/sql/sqlite.h"

namespace avp::experiment {

// A request that contradicts the recorded state (an id already taken, an answer for a trial
// that is not the participant's next one).
class Conflict : public std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Something that does not exist for this participant (e.g. a trial number).
class NotFound : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A participant's headphone screening: not run (the rule was off at registration), not
// finished, or its outcome.
enum class HeadphoneStatus { kUntested, kPending, kPassed, kFailed };
std::string_view HeadphoneStatusName(HeadphoneStatus status);  // "untested", "pending", ...

// Where a participant's session stands.
enum class SessionPhase {
  kHeadphones,  // the screening is not finished: no trial before it
  kTrials,      // practice or test trials to answer
  kDone,        // every trial answered
  kExcluded,    // failed the screening under HeadphoneRule::kExclude: the session is over
};

struct Participant {
  std::string id;
  std::string group;
  std::uint64_t seed = 0;
};

// A screening trial as the server needs it (the page gets only its number).
struct HeadphoneTrialView {
  int trial = 0;   // 1-based
  int trials = 0;  // in the screening
  HeadphoneTrialPlan plan;
};

// What the page tells at registration.
struct RegistrationDetails {
  bool consented = false;  // agreed to the consent page (its time is stored)
  std::string browser;     // what the page's browser check measured (JSON text), for the report
};

struct Registration {
  Participant participant;
  std::string token;  // the participant's session token (32 hex digits)
};

// A participant's trial as the page needs it.
struct TrialView {
  int seq = 0;           // 1-based position in the session
  int block = 0;         // 0: practice
  int trial = 0;         // 1-based within the block
  int block_trials = 0;  // trials in this block
  int blocks = 0;        // non-practice blocks in the session
  Stimulus stimulus;
  std::vector<std::string> choices;  // consonants of the stimulus's vowel, in button order
};

struct Answer {
  std::optional<std::string> response;  // a consonant; nullopt: the time ran out
  std::optional<std::int64_t> rt_ms;    // from stimulus onset; nullopt with no response
};

enum class AnswerOutcome { kRecorded, kDuplicate };

struct Progress {
  std::string participant, group;
  int answered = 0, total = 0;
  std::string registered_at;  // UTC, ISO 8601
  int replayed = 0;           // trials whose video was sent more than once (reloads)
  HeadphoneStatus headphones = HeadphoneStatus::kUntested;
  int headphones_correct = 0;  // screening trials answered right
  std::string browser;         // RegistrationDetails::browser
};

// One row of answers.csv (docs: answers format).
struct AnswerRow {
  std::string participant, group;
  int block = 0, trial = 0;  // block 0: practice
  Stimulus stimulus;
  std::optional<std::string> response;
  std::optional<std::int64_t> rt_ms;
  HeadphoneStatus headphones = HeadphoneStatus::kUntested;  // the participant's screening
};

class ExperimentDb {
 public:
  // For `serve`: creates the database for `manifest` and `design` if the file is new or
  // empty; an existing one must hold the same stimuli and design, else std::runtime_error
  // says which differs (a restart must not change the experiment under its participants).
  static ExperimentDb Create(const std::filesystem::path& path, const Manifest& manifest,
                             const DesignOptions& design);
  // For `export` and `status`: an existing database, with the stimuli and design it holds.
  static ExperimentDb Open(const std::filesystem::path& path);

  ExperimentDb(ExperimentDb&&) = default;

  const DesignOptions& design() const { return design_; }
  const std::vector<Stimulus>& stimuli() const { return stimuli_; }

  // Registers a participant with `requested_id` (letters, digits, . _ -; at most 64) or a
  // generated one (P001, P002, ...), assigns the group and plans the session. Throws
  // std::invalid_argument for a bad id, Conflict for one already registered. Plans the
  // headphone screening too unless the design's rule is off.
  Registration Register(const std::optional<std::string>& requested_id,
                        const RegistrationDetails& details = {});
  std::optional<Participant> FindByToken(const std::string& token);
  SessionPhase Phase(const std::string& participant);
  HeadphoneStatus Headphones(const std::string& participant);
  // The participant's first unanswered screening trial; nullopt when there is none.
  std::optional<HeadphoneTrialView> NextHeadphoneTrial(const std::string& participant);
  // Records the answer (1..3, the position picked as the quietest) to screening trial `trial`
  // in its own transaction; the last one also stores the outcome. A repeat of an answered
  // trial is kDuplicate. Throws NotFound, Conflict (not the next screening trial) or
  // std::invalid_argument (a response outside 1..3) as RecordAnswer.
  AnswerOutcome RecordHeadphoneAnswer(const std::string& participant, int trial, int response);

  // The participant's first unanswered trial; nullopt when the session is over. Whether it
  // may be shown yet is Phase()'s to say.
  std::optional<TrialView> NextTrial(const std::string& participant);
  // The participant's trial `seq` (answered or not). Throws NotFound.
  TrialView Trial(const std::string& participant, int seq);
  // Records the answer to trial `seq` in its own transaction. An answer to an already
  // answered trial is kDuplicate and changes nothing. Throws NotFound for a seq the participant
  // does not have, Conflict for one that is not their next trial, std::invalid_argument for a
  // response that is not one of the trial's choices or an rt_ms outside 0..time limit.
  // Conflict too while the screening is unfinished, and after it excluded the participant.
  AnswerOutcome RecordAnswer(const std::string& participant, int seq, const Answer& answer);

  // Counts one more sending of trial `seq`'s video (a reload mid-trial sends it again).
  void CountPresentation(const std::string& participant, int seq);

  std::vector<Progress> ListProgress();
  // Every answer, by participant (registration order), then session order.
  std::vector<AnswerRow> Answers();

 private:
  ExperimentDb(const std::filesystem::path& path);
  void LoadStored();
  SessionPhase PhaseLocked(const std::string& participant);

  std::unique_ptr<std::mutex> mutex_ = std::make_unique<std::mutex>();
  std::unique_ptr<sql::Database> db_;
  DesignOptions design_;
  std::vector<Stimulus> stimuli_;
};

// A random token of 32 hex digits from the system's random device.
std::string RandomToken();

}  // namespace avp::experiment

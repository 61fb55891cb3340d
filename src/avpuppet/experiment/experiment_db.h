// The experiment's database (SQLite, WAL): the stimuli and design it was started with, the
// participants with their group, seed and session token, every planned trial, and the answers.
// It is the only state of `experiment serve`: a restarted server carries on from it.
//
// Tables: settings(key, value)  -- "design": the DesignOptions as JSON
//         stimuli(id, file, item, consonant, vowel, modality, snr_db, speaker)
//         participants(id, token, grp, seed, registered_at)
//         trials(participant, seq, block, block_vowel, trial, stimulus, presentations)
//                                               -- planned at registration; videos sent
//         answers(participant, seq, response, rt_ms, answered_at)        -- NULL response: time-out
// Registration (participant + whole plan) and each answer are one transaction each; a call
// returns only after its commit, so what it reports is on disk (synchronous=FULL).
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

struct Participant {
  std::string id;
  std::string group;
  std::uint64_t seed = 0;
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
};

// One row of answers.csv (docs: answers format).
struct AnswerRow {
  std::string participant, group;
  int block = 0, trial = 0;  // block 0: practice
  Stimulus stimulus;
  std::optional<std::string> response;
  std::optional<std::int64_t> rt_ms;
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
  // std::invalid_argument for a bad id, Conflict for one already registered.
  Registration Register(const std::optional<std::string>& requested_id);
  std::optional<Participant> FindByToken(const std::string& token);
  // The participant's first unanswered trial; nullopt when the session is over.
  std::optional<TrialView> NextTrial(const std::string& participant);
  // The participant's trial `seq` (answered or not). Throws NotFound.
  TrialView Trial(const std::string& participant, int seq);
  // Records the answer to trial `seq` in its own transaction. An answer to an already
  // answered trial is kDuplicate and changes nothing. Throws NotFound for a seq the participant
  // does not have, Conflict for one that is not their next trial, std::invalid_argument for a
  // response that is not one of the trial's choices or an rt_ms outside 0..time limit.
  AnswerOutcome RecordAnswer(const std::string& participant, int seq, const Answer& answer);

  // Counts one more sending of trial `seq`'s video (a reload mid-trial sends it again).
  void CountPresentation(const std::string& participant, int seq);

  std::vector<Progress> ListProgress();
  // Every answer, by participant (registration order), then session order.
  std::vector<AnswerRow> Answers();

 private:
  ExperimentDb(const std::filesystem::path& path);
  void LoadStored();

  std::unique_ptr<std::mutex> mutex_ = std::make_unique<std::mutex>();
  std::unique_ptr<sql::Database> db_;
  DesignOptions design_;
  std::vector<Stimulus> stimuli_;
};

// A random token of 32 hex digits from the system's random device.
std::string RandomToken();

}  // namespace avp::experiment

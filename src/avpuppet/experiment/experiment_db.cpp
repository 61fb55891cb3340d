#include "avpuppet/experiment/experiment_db.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <random>

#include "avpuppet/core/utc_time.h"

namespace avp::experiment {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// Bumped with every change of the tables below; a database of another version is refused.
constexpr const char* kSchemaVersion = "2";  // 2: consent and the headphone screening

constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS settings(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS stimuli(
  id INTEGER PRIMARY KEY, file TEXT NOT NULL, item TEXT NOT NULL, consonant TEXT NOT NULL,
  vowel TEXT NOT NULL, modality TEXT NOT NULL, snr_db TEXT NOT NULL, speaker TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS participants(
  ordinal INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE, token TEXT NOT NULL UNIQUE,
  grp TEXT NOT NULL, seed INTEGER NOT NULL, registered_at TEXT NOT NULL, consented_at TEXT,
  headphones TEXT NOT NULL DEFAULT 'untested', browser TEXT NOT NULL DEFAULT '');
CREATE TABLE IF NOT EXISTS trials(
  participant TEXT NOT NULL REFERENCES participants(id), seq INTEGER NOT NULL,
  block INTEGER NOT NULL, block_vowel TEXT NOT NULL, trial INTEGER NOT NULL,
  stimulus INTEGER NOT NULL REFERENCES stimuli(id), presentations INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY(participant, seq)) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS answers(
  participant TEXT NOT NULL, seq INTEGER NOT NULL, response TEXT, rt_ms INTEGER,
  answered_at TEXT NOT NULL, PRIMARY KEY(participant, seq),
  FOREIGN KEY(participant, seq) REFERENCES trials(participant, seq)) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS headphone_trials(
  participant TEXT NOT NULL REFERENCES participants(id), trial INTEGER NOT NULL,
  quiet INTEGER NOT NULL, antiphase INTEGER NOT NULL, response INTEGER, answered_at TEXT,
  PRIMARY KEY(participant, trial)) WITHOUT ROWID;
)sql";

HeadphoneStatus ParseHeadphoneStatus(const std::string& name) {
  for (const HeadphoneStatus s : {HeadphoneStatus::kUntested, HeadphoneStatus::kPending,
                                  HeadphoneStatus::kPassed, HeadphoneStatus::kFailed})
    if (HeadphoneStatusName(s) == name) return s;
  throw std::runtime_error("bad headphone status '" + name + "' in the database");
}

json DesignJson(const DesignOptions& d) {
  json groups = json::array();
  for (const Group& g : d.groups) {
    json modalities = json::array();
    for (const Modality m : g.modalities) modalities.push_back(ModalityName(m));
    groups.push_back({{"name", g.name}, {"modalities", modalities}});
  }
  return {{"groups", groups},
          {"repetitions", d.repetitions},
          {"practice", d.practice},
          {"time_limit_ms", d.time_limit_ms},
          {"headphone_check", HeadphoneRuleName(d.headphone_check)}};
}

DesignOptions DesignFromJson(const json& j) {
  DesignOptions d;
  d.groups.clear();
  for (const json& g : j.at("groups")) {
    Group group{g.at("name").get<std::string>(), {}};
    for (const json& name : g.at("modalities")) {
      const std::optional<Modality> m = ParseModality(name.get<std::string>());
      if (!m) throw std::runtime_error("unknown modality " + name.dump() + " in the design");
      group.modalities.push_back(*m);
    }
    d.groups.push_back(std::move(group));
  }
  d.repetitions = j.at("repetitions").get<int>();
  d.practice = j.at("practice").get<int>();
  d.time_limit_ms = j.at("time_limit_ms").get<int>();
  const std::optional<HeadphoneRule> rule =
      ParseHeadphoneRule(j.at("headphone_check").get<std::string>());
  if (!rule) throw std::runtime_error("unknown headphone_check " + j.at("headphone_check").dump());
  d.headphone_check = *rule;
  return d;
}

bool ValidId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-';
  });
}

Stimulus ReadStimulus(const sql::Statement& s, int first) {
  const std::string modality = s.Text(first + 4), snr = s.Text(first + 5);
  const std::optional<Modality> m = ParseModality(modality);
  const std::optional<Snr> db = ParseSnrCell(snr);
  if (!m || !db)
    throw std::runtime_error("bad stimulus conditions in the database: '" + modality + "', '" +
                             snr + "'");
  return {.file = s.Text(first),
          .item = s.Text(first + 1),
          .consonant = s.Text(first + 2),
          .vowel = s.Text(first + 3),
          .modality = *m,
          .snr = *db,
          .speaker = s.Text(first + 6)};
}

}  // namespace

std::string_view HeadphoneStatusName(HeadphoneStatus status) {
  switch (status) {
    case HeadphoneStatus::kUntested:
      return "untested";
    case HeadphoneStatus::kPending:
      return "pending";
    case HeadphoneStatus::kPassed:
      return "passed";
    case HeadphoneStatus::kFailed:
      return "failed";
  }
  return "untested";
}

std::string RandomToken() {
  std::random_device device;  // /dev/urandom on Linux
  std::string token;
  char hex[9];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(hex, sizeof(hex), "%08x", static_cast<unsigned>(device()));
    token += hex;
  }
  return token;
}

ExperimentDb::ExperimentDb(const fs::path& path) : db_(std::make_unique<sql::Database>(path)) {}

ExperimentDb ExperimentDb::Create(const fs::path& path, const Manifest& manifest,
                                  const DesignOptions& design) {
  if (const std::string error = design.Check(manifest); !error.empty())
    throw std::runtime_error(error);
  ExperimentDb db(path);
  sql::Transaction transaction(*db.db_);
  db.db_->Execute(kSchema);
  sql::Statement has_design(*db.db_, "SELECT value FROM settings WHERE key = 'design'");
  if (!has_design.Step()) {
    sql::Statement(*db.db_, "INSERT INTO settings(key, value) VALUES('design', ?), ('schema', ?)")
        .Bind(1, std::string_view(DesignJson(design).dump()))
        .Bind(2, std::string_view(kSchemaVersion))
        .Run();
    sql::Statement insert(*db.db_,
                          "INSERT INTO stimuli(id, file, item, consonant, vowel, modality, snr_db, "
                          "speaker) VALUES(?, ?, ?, ?, ?, ?, ?, ?)");
    for (std::size_t i = 0; i < manifest.stimuli.size(); ++i) {
      const Stimulus& s = manifest.stimuli[i];
      insert.Bind(1, static_cast<std::int64_t>(i)).Bind(2, std::string_view(s.file));
      insert.Bind(3, std::string_view(s.item)).Bind(4, std::string_view(s.consonant));
      insert.Bind(5, std::string_view(s.vowel)).Bind(6, ModalityName(s.modality));
      insert.Bind(7, std::string_view(SnrCell(s.snr))).Bind(8, std::string_view(s.speaker));
      insert.Run();
      insert.Reset();
    }
  }
  transaction.Commit();
  db.LoadStored();
  if (db.stimuli_ != manifest.stimuli)
    throw std::runtime_error(path.string() + " holds an experiment on other stimuli than this " +
                             "manifest (use a new --db for a new manifest)");
  if (!(db.design_ == design))
    throw std::runtime_error(path.string() + " holds an experiment with other settings: " +
                             DesignJson(db.design_).dump() + " (use a new --db to change them)");
  return db;
}

ExperimentDb ExperimentDb::Open(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw std::runtime_error(path.string() + ": no such database");
  ExperimentDb db(path);
  db.LoadStored();
  return db;
}

void ExperimentDb::LoadStored() {
  sql::Statement schema(*db_, "SELECT value FROM settings WHERE key = 'schema'");
  const std::string version = schema.Step() ? schema.Text(0) : "none";
  if (version != kSchemaVersion)
    throw std::runtime_error(db_->name() + ": made by another version of avpuppet (schema " +
                             version + ", this one reads " + kSchemaVersion + ")");
  sql::Statement design(*db_, "SELECT value FROM settings WHERE key = 'design'");
  if (!design.Step())
    throw std::runtime_error(db_->name() + ": not an experiment database (no design)");
  try {
    design_ = DesignFromJson(json::parse(design.Text(0)));
  } catch (const json::exception& e) {
    throw std::runtime_error(db_->name() + ": bad design setting: " + e.what());
  }
  stimuli_.clear();
  sql::Statement s(*db_,
                   "SELECT file, item, consonant, vowel, modality, snr_db, speaker FROM stimuli "
                   "ORDER BY id");
  while (s.Step()) stimuli_.push_back(ReadStimulus(s, 0));
}

Registration ExperimentDb::Register(const std::optional<std::string>& requested_id,
                                    const RegistrationDetails& details) {
  if (requested_id && !ValidId(*requested_id))
    throw std::invalid_argument("participant id must be 1-64 letters, digits, '.', '_' or '-'");
  std::lock_guard lock(*mutex_);
  sql::Transaction transaction(*db_);
  std::string id;
  if (requested_id) {
    sql::Statement taken(*db_, "SELECT 1 FROM participants WHERE id = ?");
    if (taken.Bind(1, std::string_view(*requested_id)).Step())
      throw Conflict("participant '" + *requested_id + "' is already registered");
    id = *requested_id;
  } else {
    sql::Statement count(*db_, "SELECT COUNT(*) FROM participants");
    count.Step();
    sql::Statement taken(*db_, "SELECT 1 FROM participants WHERE id = ?");
    for (std::int64_t n = count.Integer(0) + 1;; ++n) {
      char text[24];
      std::snprintf(text, sizeof(text), "P%03lld", static_cast<long long>(n));
      taken.Reset();
      if (!taken.Bind(1, std::string_view(text)).Step()) {
        id = text;
        break;
      }
    }
  }

  std::vector<int> counts(design_.groups.size(), 0);
  sql::Statement per_group(*db_, "SELECT grp, COUNT(*) FROM participants GROUP BY grp");
  while (per_group.Step())
    for (std::size_t g = 0; g < design_.groups.size(); ++g)
      if (design_.groups[g].name == per_group.Text(0))
        counts[g] = static_cast<int>(per_group.Integer(1));

  // SQLite integers are signed 64-bit: keep the seed below 2^63 so it reads back unchanged.
  std::random_device device;
  const std::uint64_t seed =
      ((std::uint64_t{device()} << 32) | std::uint64_t{device()}) & 0x7fffffffffffffffULL;
  const Group& group = design_.groups[AssignGroup(counts, seed)];
  Registration registration{{id, group.name, seed}, RandomToken()};

  const bool screened = design_.headphone_check != HeadphoneRule::kOff;
  const std::string now = UtcNow();
  sql::Statement(*db_,
                 "INSERT INTO participants(id, token, grp, seed, registered_at, consented_at, "
                 "headphones, browser) VALUES(?, ?, ?, ?, ?, ?, ?, ?)")
      .Bind(1, std::string_view(id))
      .Bind(2, std::string_view(registration.token))
      .Bind(3, std::string_view(group.name))
      .Bind(4, static_cast<std::int64_t>(seed))
      .Bind(5, std::string_view(now))
      .Bind(6, details.consented ? std::optional<std::string>(now) : std::nullopt)
      .Bind(7,
            HeadphoneStatusName(screened ? HeadphoneStatus::kPending : HeadphoneStatus::kUntested))
      .Bind(8, std::string_view(details.browser))
      .Run();
  if (screened) {
    sql::Statement screen(*db_,
                          "INSERT INTO headphone_trials(participant, trial, quiet, antiphase) "
                          "VALUES(?, ?, ?, ?)");
    const std::vector<HeadphoneTrialPlan> trials = PlanHeadphoneScreen(seed);
    for (std::size_t i = 0; i < trials.size(); ++i) {
      screen.Bind(1, std::string_view(id)).Bind(2, static_cast<std::int64_t>(i + 1));
      screen.Bind(3, std::int64_t{trials[i].quiet}).Bind(4, std::int64_t{trials[i].antiphase});
      screen.Run();
      screen.Reset();
    }
  }
  sql::Statement insert(*db_,
                        "INSERT INTO trials(participant, seq, block, block_vowel, trial, "
                        "stimulus) VALUES(?, ?, ?, ?, ?, ?)");
  const std::vector<PlannedTrial> plan = PlanSession(stimuli_, group, design_, seed);
  for (std::size_t i = 0; i < plan.size(); ++i) {
    insert.Bind(1, std::string_view(id)).Bind(2, static_cast<std::int64_t>(i + 1));
    insert.Bind(3, std::int64_t{plan[i].block}).Bind(4, std::string_view(plan[i].block_vowel));
    insert.Bind(5, std::int64_t{plan[i].trial}).Bind(6, std::int64_t{plan[i].stimulus});
    insert.Run();
    insert.Reset();
  }
  transaction.Commit();
  return registration;
}

std::optional<Participant> ExperimentDb::FindByToken(const std::string& token) {
  std::lock_guard lock(*mutex_);
  sql::Statement s(*db_, "SELECT id, grp, seed FROM participants WHERE token = ?");
  if (!s.Bind(1, std::string_view(token)).Step()) return std::nullopt;
  return Participant{s.Text(0), s.Text(1), static_cast<std::uint64_t>(s.Integer(2))};
}

namespace {

// trials t (+ its stimulus) -> TrialView; the statement's columns are seq, block, trial,
// block_trials, blocks, then the stimulus's seven.
TrialView ReadTrial(const sql::Statement& s, const std::vector<Stimulus>& stimuli) {
  TrialView view;
  view.seq = static_cast<int>(s.Integer(0));
  view.block = static_cast<int>(s.Integer(1));
  view.trial = static_cast<int>(s.Integer(2));
  view.block_trials = static_cast<int>(s.Integer(3));
  view.blocks = static_cast<int>(s.Integer(4));
  view.stimulus = ReadStimulus(s, 5);
  view.choices = ConsonantsOf(stimuli, view.stimulus.vowel);
  return view;
}

constexpr const char* kTrialColumns =
    "SELECT t.seq, t.block, t.trial, "
    "(SELECT COUNT(*) FROM trials b WHERE b.participant = t.participant AND b.block = t.block), "
    "(SELECT COUNT(DISTINCT block) FROM trials b WHERE b.participant = t.participant AND "
    "b.block > 0), "
    "s.file, s.item, s.consonant, s.vowel, s.modality, s.snr_db, s.speaker "
    "FROM trials t JOIN stimuli s ON s.id = t.stimulus ";

}  // namespace

SessionPhase ExperimentDb::PhaseLocked(const std::string& participant) {
  sql::Statement s(*db_,
                   "SELECT headphones, NOT EXISTS (SELECT 1 FROM trials t WHERE t.participant = "
                   "p.id AND NOT EXISTS (SELECT 1 FROM answers a WHERE a.participant = "
                   "t.participant AND a.seq = t.seq)) FROM participants p WHERE p.id = ?");
  if (!s.Bind(1, std::string_view(participant)).Step())
    throw NotFound("no participant '" + participant + "'");
  const HeadphoneStatus headphones = ParseHeadphoneStatus(s.Text(0));
  if (headphones == HeadphoneStatus::kPending) return SessionPhase::kHeadphones;
  if (headphones == HeadphoneStatus::kFailed && design_.headphone_check == HeadphoneRule::kExclude)
    return SessionPhase::kExcluded;
  return s.Integer(1) != 0 ? SessionPhase::kDone : SessionPhase::kTrials;
}

HeadphoneStatus ExperimentDb::Headphones(const std::string& participant) {
  std::lock_guard lock(*mutex_);
  sql::Statement s(*db_, "SELECT headphones FROM participants WHERE id = ?");
  if (!s.Bind(1, std::string_view(participant)).Step())
    throw NotFound("no participant '" + participant + "'");
  return ParseHeadphoneStatus(s.Text(0));
}

SessionPhase ExperimentDb::Phase(const std::string& participant) {
  std::lock_guard lock(*mutex_);
  return PhaseLocked(participant);
}

std::optional<HeadphoneTrialView> ExperimentDb::NextHeadphoneTrial(const std::string& participant) {
  std::lock_guard lock(*mutex_);
  sql::Statement s(*db_,
                   "SELECT trial, quiet, antiphase, (SELECT COUNT(*) FROM headphone_trials b "
                   "WHERE b.participant = h.participant) FROM headphone_trials h "
                   "WHERE participant = ? AND response IS NULL ORDER BY trial LIMIT 1");
  if (!s.Bind(1, std::string_view(participant)).Step()) return std::nullopt;
  return HeadphoneTrialView{static_cast<int>(s.Integer(0)),
                            static_cast<int>(s.Integer(3)),
                            {static_cast<int>(s.Integer(1)), static_cast<int>(s.Integer(2))}};
}

AnswerOutcome ExperimentDb::RecordHeadphoneAnswer(const std::string& participant, int trial,
                                                  int response) {
  std::lock_guard lock(*mutex_);
  sql::Transaction transaction(*db_);
  sql::Statement row(*db_,
                     "SELECT response FROM headphone_trials WHERE participant = ? AND trial = ?");
  if (!row.Bind(1, std::string_view(participant)).Bind(2, std::int64_t{trial}).Step())
    throw NotFound("no headphone screening trial " + std::to_string(trial) +
                   " for this participant");
  if (!row.IsNull(0)) return AnswerOutcome::kDuplicate;  // rolls back: changes nothing
  sql::Statement next(*db_,
                      "SELECT MIN(trial) FROM headphone_trials WHERE participant = ? AND "
                      "response IS NULL");
  next.Bind(1, std::string_view(participant)).Step();
  if (next.Integer(0) != trial)
    throw Conflict("screening trial " + std::to_string(trial) + " is not the next one (" +
                   std::to_string(next.Integer(0)) + " is)");
  if (response < 1 || response > 3)
    throw std::invalid_argument("a screening response is 1, 2 or 3, not " +
                                std::to_string(response));
  sql::Statement(*db_,
                 "UPDATE headphone_trials SET response = ?, answered_at = ? WHERE "
                 "participant = ? AND trial = ?")
      .Bind(1, std::int64_t{response})
      .Bind(2, std::string_view(UtcNow()))
      .Bind(3, std::string_view(participant))
      .Bind(4, std::int64_t{trial})
      .Run();
  sql::Statement tally(*db_,
                       "SELECT SUM(response IS NULL), SUM(response = quiet) FROM "
                       "headphone_trials WHERE participant = ?");
  tally.Bind(1, std::string_view(participant)).Step();
  if (tally.Integer(0) == 0) {  // the last one: the outcome
    const bool passed = tally.Integer(1) >= HeadphoneScreenOptions().pass_correct;
    sql::Statement(*db_, "UPDATE participants SET headphones = ? WHERE id = ?")
        .Bind(1, HeadphoneStatusName(passed ? HeadphoneStatus::kPassed : HeadphoneStatus::kFailed))
        .Bind(2, std::string_view(participant))
        .Run();
  }
  transaction.Commit();
  return AnswerOutcome::kRecorded;
}

std::optional<TrialView> ExperimentDb::NextTrial(const std::string& participant) {
  std::lock_guard lock(*mutex_);
  sql::Statement s(*db_, std::string(kTrialColumns) +
                             "WHERE t.participant = ? AND NOT EXISTS (SELECT 1 FROM answers a "
                             "WHERE a.participant = t.participant AND a.seq = t.seq) "
                             "ORDER BY t.seq LIMIT 1");
  if (!s.Bind(1, std::string_view(participant)).Step()) return std::nullopt;
  return ReadTrial(s, stimuli_);
}

TrialView ExperimentDb::Trial(const std::string& participant, int seq) {
  std::lock_guard lock(*mutex_);
  sql::Statement s(*db_, std::string(kTrialColumns) + "WHERE t.participant = ? AND t.seq = ?");
  if (!s.Bind(1, std::string_view(participant)).Bind(2, std::int64_t{seq}).Step())
    throw NotFound("no trial " + std::to_string(seq) + " for this participant");
  return ReadTrial(s, stimuli_);
}

AnswerOutcome ExperimentDb::RecordAnswer(const std::string& participant, int seq,
                                         const Answer& answer) {
  std::lock_guard lock(*mutex_);
  sql::Transaction transaction(*db_);
  sql::Statement trial(*db_,
                       "SELECT s.vowel FROM trials t JOIN stimuli s ON s.id = t.stimulus "
                       "WHERE t.participant = ? AND t.seq = ?");
  if (!trial.Bind(1, std::string_view(participant)).Bind(2, std::int64_t{seq}).Step())
    throw NotFound("no trial " + std::to_string(seq) + " for this participant");
  const std::string vowel = trial.Text(0);

  sql::Statement done(*db_, "SELECT 1 FROM answers WHERE participant = ? AND seq = ?");
  if (done.Bind(1, std::string_view(participant)).Bind(2, std::int64_t{seq}).Step())
    return AnswerOutcome::kDuplicate;  // the transaction rolls back: it changed nothing

  sql::Statement next(*db_,
                      "SELECT MIN(t.seq) FROM trials t WHERE t.participant = ? AND NOT EXISTS "
                      "(SELECT 1 FROM answers a WHERE a.participant = t.participant AND "
                      "a.seq = t.seq)");
  next.Bind(1, std::string_view(participant)).Step();
  if (next.IsNull(0)) throw Conflict("this participant's session is over");
  switch (PhaseLocked(participant)) {
    case SessionPhase::kHeadphones:
      throw Conflict("the headphone screening comes before the trials");
    case SessionPhase::kExcluded:
      throw Conflict("this participant's session is over (excluded by the headphone screening)");
    default:
      break;
  }
  if (next.Integer(0) != seq)
    throw Conflict("trial " + std::to_string(seq) + " is not this participant's next trial (" +
                   std::to_string(next.Integer(0)) + " is)");

  if (answer.response) {
    const std::vector<std::string> choices = ConsonantsOf(stimuli_, vowel);
    if (std::find(choices.begin(), choices.end(), *answer.response) == choices.end())
      throw std::invalid_argument("response '" + answer.response->substr(0, 20) +
                                  "' is not one of this trial's choices");
    if (!answer.rt_ms || *answer.rt_ms < 0 || *answer.rt_ms > design_.time_limit_ms)
      throw std::invalid_argument("rt_ms must be 0.." + std::to_string(design_.time_limit_ms) +
                                  " with a response");
  } else if (answer.rt_ms) {
    throw std::invalid_argument("a time-out (no response) has no rt_ms");
  }
  sql::Statement(*db_,
                 "INSERT INTO answers(participant, seq, response, rt_ms, answered_at) "
                 "VALUES(?, ?, ?, ?, ?)")
      .Bind(1, std::string_view(participant))
      .Bind(2, std::int64_t{seq})
      .Bind(3, answer.response)
      .Bind(4, answer.rt_ms)
      .Bind(5, std::string_view(UtcNow()))
      .Run();
  transaction.Commit();
  return AnswerOutcome::kRecorded;
}

void ExperimentDb::CountPresentation(const std::string& participant, int seq) {
  std::lock_guard lock(*mutex_);
  sql::Statement(*db_,
                 "UPDATE trials SET presentations = presentations + 1 WHERE participant = ? AND "
                 "seq = ?")
      .Bind(1, std::string_view(participant))
      .Bind(2, std::int64_t{seq})
      .Run();
}

std::vector<Progress> ExperimentDb::ListProgress() {
  std::lock_guard lock(*mutex_);
  sql::Statement s(*db_,
                   "SELECT p.id, p.grp, "
                   "(SELECT COUNT(*) FROM answers a WHERE a.participant = p.id), "
                   "(SELECT COUNT(*) FROM trials t WHERE t.participant = p.id), p.registered_at, "
                   "(SELECT COUNT(*) FROM trials t WHERE t.participant = p.id AND "
                   "t.presentations > 1), p.headphones, "
                   "(SELECT COUNT(*) FROM headphone_trials h WHERE h.participant = p.id AND "
                   "h.response = h.quiet), p.browser FROM participants p ORDER BY p.ordinal");
  std::vector<Progress> list;
  while (s.Step())
    list.push_back({s.Text(0), s.Text(1), static_cast<int>(s.Integer(2)),
                    static_cast<int>(s.Integer(3)), s.Text(4), static_cast<int>(s.Integer(5)),
                    ParseHeadphoneStatus(s.Text(6)), static_cast<int>(s.Integer(7)), s.Text(8)});
  return list;
}

std::vector<AnswerRow> ExperimentDb::Answers() {
  std::lock_guard lock(*mutex_);
  sql::Statement s(*db_,
                   "SELECT p.id, p.grp, t.block, t.trial, s.file, s.item, s.consonant, s.vowel, "
                   "s.modality, s.snr_db, s.speaker, a.response, a.rt_ms, p.headphones "
                   "FROM answers a JOIN trials t ON t.participant = a.participant AND "
                   "t.seq = a.seq JOIN participants p ON p.id = a.participant "
                   "JOIN stimuli s ON s.id = t.stimulus ORDER BY p.ordinal, t.seq");
  std::vector<AnswerRow> rows;
  while (s.Step())
    rows.push_back({s.Text(0), s.Text(1), static_cast<int>(s.Integer(2)),
                    static_cast<int>(s.Integer(3)), ReadStimulus(s, 4), s.OptionalText(11),
                    s.OptionalInteger(12), ParseHeadphoneStatus(s.Text(13))});
  return rows;
}

}  // namespace avp::experiment

// The experiment database: registration with group and planned session, answers validated and
// recorded once, resume after reopening, the export rows.
#include "avpuppet/experiment/experiment_db.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <set>

#include "avpuppet/core/testing/error_of.h"
#include "avpuppet/core/testing/temp_dir.h"
#include "avpuppet/experiment/answers_csv.h"
#include "avpuppet/experiment/placeholder_manifest.h"

namespace avp::experiment {
namespace {

using avp::testing::ErrorOf;

class ExperimentDbTest : public ::testing::Test {
 protected:
  ExperimentDbTest()
      : manifest_(ReadManifest(WritePlaceholderManifest(dir_ / "stimuli"))),
        path_(dir_ / "results.sqlite") {}
  ExperimentDb Create() { return ExperimentDb::Create(path_, manifest_, design_); }

  avp::testing::TempDir dir_;
  Manifest manifest_;  // 2 vowels x 2 consonants x 1 item x Clear x 4 modalities
  DesignOptions design_{.repetitions = 2, .practice = 3};
  std::filesystem::path path_;
};

// Trials per session: 3 practice + 2 vowels x (2 modalities x 2 consonants x 2 repetitions).
constexpr int kSessionTrials = 3 + 2 * 8;

TEST_F(ExperimentDbTest, RegistersWithBalancedGroupsAndPlannedSessions) {
  ExperimentDb db = Create();
  std::map<std::string, int> groups;
  std::set<std::string> tokens;
  for (int i = 0; i < 5; ++i) {
    const Registration r = db.Register(std::nullopt);
    EXPECT_EQ(r.participant.id, "P00" + std::to_string(i + 1));
    EXPECT_EQ(r.token.size(), 32u);
    tokens.insert(r.token);
    ++groups[r.participant.group];
    EXPECT_LE(std::abs(groups["human"] - groups["avatar"]), 1);
    const auto found = db.FindByToken(r.token);
    ASSERT_TRUE(found);
    EXPECT_EQ(found->id, r.participant.id);
  }
  EXPECT_EQ(tokens.size(), 5u);
  EXPECT_FALSE(db.FindByToken("0123456789abcdef0123456789abcdef"));
  const Registration typed = db.Register("anna-2");
  EXPECT_EQ(typed.participant.id, "anna-2");
  EXPECT_THROW(db.Register("anna-2"), Conflict);
  EXPECT_THROW(db.Register("anna 2"), std::invalid_argument);
  EXPECT_THROW(db.Register(std::string(65, 'a')), std::invalid_argument);
  const std::vector<Progress> progress = db.ListProgress();
  ASSERT_EQ(progress.size(), 6u);
  for (const Progress& p : progress) EXPECT_EQ(p.total, kSessionTrials);
}

// Answers every trial with the trial's first choice, except every fifth, a time-out.
void AnswerAll(ExperimentDb& db, const std::string& id) {
  while (const auto t = db.NextTrial(id)) {
    const Answer a = t->seq % 5 == 0 ? Answer{} : Answer{t->choices[0], 500 + t->seq};
    ASSERT_EQ(db.RecordAnswer(id, t->seq, a), AnswerOutcome::kRecorded);
  }
}

TEST_F(ExperimentDbTest, StoresTheSessionItsSeedPlans) {
  ExperimentDb db = Create();
  const Registration r = db.Register("p1");
  AnswerAll(db, r.participant.id);
  const std::vector<PlannedTrial> plan = PlanSession(
      manifest_.stimuli, r.participant.group == "human" ? design_.groups[0] : design_.groups[1],
      design_, r.participant.seed);
  const std::vector<AnswerRow> rows = db.Answers();
  ASSERT_EQ(rows.size(), plan.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].block, plan[i].block);
    EXPECT_EQ(rows[i].trial, plan[i].trial);
    EXPECT_EQ(rows[i].stimulus, manifest_.stimuli[static_cast<std::size_t>(plan[i].stimulus)]);
  }
}

TEST_F(ExperimentDbTest, ValidatesAnswersAndRecordsEachOnce) {
  ExperimentDb db = Create();
  const std::string id = db.Register(std::nullopt).participant.id;
  const TrialView first = *db.NextTrial(id);
  EXPECT_EQ(first.seq, 1);
  EXPECT_EQ(first.block, 0);
  EXPECT_EQ(first.block_trials, 3);
  EXPECT_EQ(first.blocks, 2);
  EXPECT_EQ(first.choices, (std::vector<std::string>{"b", "d"}));

  EXPECT_THROW(db.RecordAnswer(id, 2, {"b", 100}), Conflict);  // not the next trial
  EXPECT_THROW(db.RecordAnswer(id, 99, {"b", 100}), NotFound);
  EXPECT_THROW(db.RecordAnswer("nobody", 1, {"b", 100}), NotFound);
  EXPECT_THROW(db.RecordAnswer(id, 1, {"x", 100}), std::invalid_argument);
  EXPECT_THROW(db.RecordAnswer(id, 1, {"b", std::nullopt}), std::invalid_argument);
  EXPECT_THROW(db.RecordAnswer(id, 1, {"b", 4001}), std::invalid_argument);
  EXPECT_THROW(db.RecordAnswer(id, 1, {std::nullopt, 100}), std::invalid_argument);
  EXPECT_EQ(db.Answers().size(), 0u);

  EXPECT_EQ(db.RecordAnswer(id, 1, {"d", 812}), AnswerOutcome::kRecorded);
  EXPECT_EQ(db.RecordAnswer(id, 1, {"d", 812}), AnswerOutcome::kDuplicate);
  EXPECT_EQ(db.RecordAnswer(id, 1, {"b", 300}), AnswerOutcome::kDuplicate);  // first one stays
  ASSERT_EQ(db.Answers().size(), 1u);
  EXPECT_EQ(db.Answers()[0].response, "d");
  EXPECT_EQ(db.Answers()[0].rt_ms, 812);
  EXPECT_EQ(db.NextTrial(id)->seq, 2);
  EXPECT_EQ(db.RecordAnswer(id, 2, {}), AnswerOutcome::kRecorded);  // a time-out
  EXPECT_EQ(db.NextTrial(id)->seq, 3);
}

TEST_F(ExperimentDbTest, ResumesAfterReopening) {
  std::string id, token;
  {
    ExperimentDb db = Create();
    const Registration r = db.Register(std::nullopt);
    id = r.participant.id;
    token = r.token;
    for (int seq = 1; seq <= 7; ++seq)
      ASSERT_EQ(db.RecordAnswer(id, seq, {db.Trial(id, seq).choices[1], 600}),
                AnswerOutcome::kRecorded);
  }
  ExperimentDb db = Create();
  ASSERT_TRUE(db.FindByToken(token));
  EXPECT_EQ(db.NextTrial(id)->seq, 8);
  EXPECT_EQ(db.RecordAnswer(id, 7, {"b", 600}), AnswerOutcome::kDuplicate);
  AnswerAll(db, id);
  EXPECT_FALSE(db.NextTrial(id));
  EXPECT_EQ(db.Answers().size(), static_cast<std::size_t>(kSessionTrials));
  EXPECT_EQ(db.RecordAnswer(id, kSessionTrials, {"b", 1}), AnswerOutcome::kDuplicate);
}

TEST_F(ExperimentDbTest, RefusesAnotherManifestOrDesign) {
  { Create(); }
  DesignOptions other = design_;
  other.repetitions = 1;
  EXPECT_NE(ErrorOf([&] {
              ExperimentDb::Create(path_, manifest_, other);
            }).find("holds an experiment with other settings"),
            std::string::npos);
  Manifest fewer = manifest_;
  fewer.stimuli.pop_back();
  EXPECT_NE(ErrorOf([&] {
              ExperimentDb::Create(path_, fewer, design_);
            }).find("holds an experiment on other stimuli"),
            std::string::npos);
  EXPECT_EQ(ExperimentDb::Open(path_).design(), design_);
  EXPECT_EQ(ExperimentDb::Open(path_).stimuli(), manifest_.stimuli);
  EXPECT_EQ(ErrorOf([&] { ExperimentDb::Open(dir_ / "none.sqlite"); }),
            (dir_ / "none.sqlite").string() + ": no such database");
  {
    sql::Database raw(path_);
    raw.Execute("UPDATE settings SET value = '0' WHERE key = 'schema'");
  }
  EXPECT_EQ(ErrorOf([&] { ExperimentDb::Open(path_); }),
            path_.string() + ": made by another version of avpuppet (schema 0, this one reads 2)");
  EXPECT_NE(ErrorOf([&] { Create(); }).find("made by another version"), std::string::npos);
}

TEST_F(ExperimentDbTest, ExportsTheAnswersFormat) {
  ExperimentDb db = Create();
  const std::string id = db.Register("p7").participant.id;
  const TrialView t1 = *db.NextTrial(id);
  db.RecordAnswer(id, 1, {t1.stimulus.consonant, 640});
  db.RecordAnswer(id, 2, {});
  for (int seq = 3; seq <= 4; ++seq) {
    const TrialView t = db.Trial(id, seq);
    db.RecordAnswer(id, seq, {t.stimulus.consonant == "b" ? "d" : "b", 1200});
  }
  const std::vector<AnswerRow> rows = db.Answers();
  const std::string csv = AnswersCsv(rows);
  const std::string group = rows[0].group;
  const auto row = [&](int i, const std::string& block, const std::string& tail) {
    const Stimulus& s = rows[static_cast<std::size_t>(i)].stimulus;
    return "p7," + group + "," + block + "," +
           std::to_string(rows[static_cast<std::size_t>(i)].trial) + "," + s.vowel + "," +
           s.consonant + "," + s.item + "," + std::string(ModalityName(s.modality)) + ",," + tail +
           ",untested\n";
  };
  const TrialView t2 = db.Trial(id, 2), t3 = db.Trial(id, 3), t4 = db.Trial(id, 4);
  const std::string expected =
      std::string(kAnswersHeader) + "\n" + row(0, "practice", t1.stimulus.consonant + ",1,640") +
      row(1, "practice", ",0,") +
      row(2, "practice", (t3.stimulus.consonant == "b" ? "d" : "b") + std::string(",0,1200")) +
      row(3, "1", (t4.stimulus.consonant == "b" ? "d" : "b") + std::string(",0,1200"));
  EXPECT_EQ(csv, expected);
  EXPECT_EQ(rows[3].trial, 1);
  EXPECT_EQ(t2.block, 0);
  WriteAnswersCsv(dir_ / "answers.csv", rows);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "answers.csv"));
}

// Answers the participant's screening: `right` trials with the target, the rest with the
// antiphase tone (a loudspeaker listener's pick).
void AnswerScreening(ExperimentDb& db, const std::string& id, int right) {
  for (int n = 0; n < 6; ++n) {
    const std::optional<HeadphoneTrialView> h = db.NextHeadphoneTrial(id);
    ASSERT_TRUE(h);
    EXPECT_EQ(h->trial, n + 1);
    EXPECT_EQ(h->trials, 6);
    EXPECT_EQ(db.Phase(id), SessionPhase::kHeadphones);
    EXPECT_EQ(db.RecordHeadphoneAnswer(id, h->trial, n < right ? h->plan.quiet : h->plan.antiphase),
              AnswerOutcome::kRecorded);
  }
  EXPECT_FALSE(db.NextHeadphoneTrial(id));
}

TEST_F(ExperimentDbTest, HeadphoneScreeningComesFirstAndPassesAtFiveRight) {
  design_.headphone_check = HeadphoneRule::kExclude;
  ExperimentDb db = Create();
  const std::string id =
      db.Register("p1", {.consented = true, .browser = R"({"browser":"chrome"})"}).participant.id;
  EXPECT_EQ(db.Phase(id), SessionPhase::kHeadphones);
  EXPECT_EQ(db.Headphones(id), HeadphoneStatus::kPending);
  EXPECT_THROW(db.RecordAnswer(id, 1, {}), Conflict);  // no trial before the screening
  EXPECT_THROW(db.RecordHeadphoneAnswer(id, 2, 1), Conflict);
  EXPECT_THROW(db.RecordHeadphoneAnswer(id, 7, 1), NotFound);
  EXPECT_THROW(db.RecordHeadphoneAnswer(id, 1, 4), std::invalid_argument);
  AnswerScreening(db, id, 5);
  EXPECT_EQ(db.RecordHeadphoneAnswer(id, 6, 1), AnswerOutcome::kDuplicate);
  EXPECT_EQ(db.Headphones(id), HeadphoneStatus::kPassed);
  EXPECT_EQ(db.Phase(id), SessionPhase::kTrials);
  EXPECT_EQ(db.RecordAnswer(id, 1, {}), AnswerOutcome::kRecorded);
  EXPECT_EQ(db.Answers().at(0).headphones, HeadphoneStatus::kPassed);
  EXPECT_EQ(db.ListProgress().at(0).headphones_correct, 5);
  EXPECT_EQ(db.ListProgress().at(0).browser, R"({"browser":"chrome"})");
}

TEST_F(ExperimentDbTest, FailedScreeningExcludesOrFlags) {
  design_.headphone_check = HeadphoneRule::kExclude;
  {
    ExperimentDb db = Create();
    const std::string id = db.Register("p1").participant.id;
    AnswerScreening(db, id, 4);
    EXPECT_EQ(db.Headphones(id), HeadphoneStatus::kFailed);
    EXPECT_EQ(db.Phase(id), SessionPhase::kExcluded);
    EXPECT_NE(ErrorOf([&] { db.RecordAnswer(id, 1, {}); }).find("excluded"), std::string::npos);
  }
  // The outcome is on disk: a reopened database still excludes them.
  EXPECT_EQ(Create().Phase("p1"), SessionPhase::kExcluded);

  design_.headphone_check = HeadphoneRule::kFlag;
  path_ = dir_ / "flag.sqlite";
  ExperimentDb db = Create();
  const std::string id = db.Register("p2").participant.id;
  AnswerScreening(db, id, 0);
  EXPECT_EQ(db.Phase(id), SessionPhase::kTrials);
  EXPECT_EQ(db.RecordAnswer(id, 1, {}), AnswerOutcome::kRecorded);
  const std::string csv = AnswersCsv(db.Answers());
  EXPECT_NE(csv.find(",failed\n"), std::string::npos) << csv;
}

TEST_F(ExperimentDbTest, NoScreeningWhenTheRuleIsOff) {
  ExperimentDb db = Create();
  const std::string id = db.Register("p1").participant.id;
  EXPECT_EQ(db.Phase(id), SessionPhase::kTrials);
  EXPECT_EQ(db.Headphones(id), HeadphoneStatus::kUntested);
  EXPECT_FALSE(db.NextHeadphoneTrial(id));
  EXPECT_THROW(db.RecordHeadphoneAnswer(id, 1, 1), NotFound);
}

}  // namespace
}  // namespace avp::experiment

// Test-only: a PassProgress hook that records its calls, and the checks every job's progress
// must pass (issue 20): each pass reported once under its own name, its frames counted up one
// by one from 1 to a total known from the start.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "avpuppet/core/pass_progress.h"

namespace avp::testing {

class PassRecorder {
 public:
  struct Call {
    std::string pass;
    int done = 0, total = 0;
  };

  // The hook for a job's options; the recorder must outlive the job.
  PassProgress Hook() {
    return [this](const std::string& pass, int done, int total) {
      calls_.push_back({pass, done, total});
    };
  }

  const std::vector<Call>& calls() const { return calls_; }

  // The passes in the order they started.
  std::vector<std::string> Passes() const {
    std::vector<std::string> passes;
    for (std::size_t k = 0; k < calls_.size(); ++k)
      if (k == 0 || calls_[k].pass != calls_[k - 1].pass) passes.push_back(calls_[k].pass);
    return passes;
  }

  // "" when every pass counted 1, 2, ... up to its total (> 0, the same in all its calls) and
  // no pass started twice; else what went wrong first.
  std::string Problems() const {
    std::vector<std::string> seen;
    for (std::size_t k = 0; k < calls_.size(); ++k) {
      const Call& c = calls_[k];
      const std::string where =
          "'" + c.pass + "' at " + std::to_string(c.done) + "/" + std::to_string(c.total) + ": ";
      const bool starts = k == 0 || c.pass != calls_[k - 1].pass;
      if (starts) {
        if (std::find(seen.begin(), seen.end(), c.pass) != seen.end())
          return where + "the pass started again";
        seen.push_back(c.pass);
      }
      if (c.total <= 0) return where + "no total";
      if (c.done != (starts ? 1 : calls_[k - 1].done + 1)) return where + "not the next frame";
      if (!starts && c.total != calls_[k - 1].total) return where + "the total changed";
      const bool ends = k + 1 == calls_.size() || calls_[k + 1].pass != c.pass;
      if (ends && c.done != c.total) return where + "ended short of its total";
    }
    return "";
  }

 private:
  std::vector<Call> calls_;
};

}  // namespace avp::testing

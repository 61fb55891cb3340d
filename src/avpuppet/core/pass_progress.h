// How a library job reports its passes over frames (tracking a video, decoding it again for the
// crops, rendering the avatar) to its caller. The caller owns the terminal: a library never
// prints progress itself; the CLI turns these calls into its progress lines (cli::PassLines).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

namespace avp {

// `pass` names the pass as a user would ("tracking b1.mp4", "rendering b1 AAV"); `done` of `total`
// frames (total <= 0: not known) rises through a pass; a call with another name starts the next
// pass. Called on one thread at a time, never after the job returns.
using PassProgress = std::function<void(const std::string& pass, int done, int total)>;

// Calls `progress` when there is one.
inline void ReportPass(const PassProgress& progress, const std::string& pass, int done, int total) {
  if (progress) progress(pass, done, total);
}

// "`verb` FILE (i/n)": the pass over input i (from 0) of n, named by the input's file name (a
// progress line must fit on one terminal line), without the count for a single input.
inline std::string InputPass(const std::string& verb, const std::filesystem::path& input,
                             std::size_t i, std::size_t n) {
  std::string pass = verb + " " + input.filename().string();
  if (n > 1) pass += " (" + std::to_string(i + 1) + "/" + std::to_string(n) + ")";
  return pass;
}

}  // namespace avp

// What a run that a signal ends leaves behind: nothing. Every temporary output (atomic_file.h's
// PartialPath files and StagingFolders) is registered here while it exists, and
// RemoveTemporariesOnSignal() has the signals that end a process by default remove them first,
// then end the process as the signal would have (the parent sees it killed by that signal).
// cli::Interrupt takes SIGINT, SIGTERM and SIGHUP over while a command that stops cleanly runs.
//
// Thread safety: Register/Unregister from any thread; RemoveTemporaries from a signal handler.
#pragma once

#include <filesystem>

namespace avp {

// Records a temporary file or folder (a folder goes with everything in it) to remove if a
// signal ends the process. A path of PATH_MAX bytes or more is not recorded.
void RegisterTemporary(const std::filesystem::path& path);
// Forgets `path` (committed under its final name, or removed). Unknown paths are ignored.
void UnregisterTemporary(const std::filesystem::path& path);
// The number of temporaries recorded now.
int RegisteredTemporaries();

// Records a child process that may be writing a temporary (ffmpeg encoding into one), so that a
// signal ending the process kills and reaps it before the temporaries go: it could otherwise
// create or finish its file after they were removed. Up to 64 at once; `pid` > 0.
void RegisterChild(int pid);
void UnregisterChild(int pid);

// Kills and reaps every recorded child, then removes every recorded temporary. Async-signal-
// safe: system calls only, no allocation, no lock; a temporary being recorded or forgotten at
// that moment may be missed.
void RemoveTemporaries() noexcept;

// Installs the handler for the signals whose default action ends the process (HUP, INT, QUIT,
// PIPE, ALRM, TERM, USR1, USR2, XCPU, XFSZ, VTALRM, PROF, and the crashes ABRT, BUS, FPE, ILL,
// SEGV), each only where its disposition is still the default: a signal the parent made the
// process ignore (nohup) stays ignored, and a sanitizer's own crash handler stays in place.
// Call once, early in main(); a library never installs it.
void RemoveTemporariesOnSignal();

// The handler itself, for a handler of one's own that gives up (cli::Interrupt on a second
// signal): removes the temporaries and ends the process with `signal`'s default action.
[[noreturn]] void EndWithSignal(int signal) noexcept;

}  // namespace avp

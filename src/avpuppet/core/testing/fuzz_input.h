// Test-only: what every libFuzzer harness (avp_fuzzer in cmake/avpuppet.cmake, scripts/fuzz)
// shares. A harness writes the fuzzer's bytes to a file, because the parsers under test read
// files as the commands do, and runs the parser through ExpectReadsOrRefuses, which holds it to
// the rule every command's error output relies on:
//
//   a parser either returns, or throws a std::exception whose message is one printable line
//   that names the file (what `avpuppet` prints as its one-line error).
//
// Anything else is a finding and aborts, so that libFuzzer saves the input: std::bad_alloc or
// std::length_error (a size taken from the file unchecked), a message without the file's name,
// one spread over lines or carrying control bytes copied from the file, an exception that is not
// a std::exception. AddressSanitizer and UBSan catch the memory errors and undefined behaviour.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <new>
#include <stdexcept>
#include <string>
#include <string_view>

namespace avp::testing {

// This process's scratch folder for fuzz inputs (under /dev/shm when it exists, else the temp
// folder), created on first use and removed at exit.
const std::filesystem::path& FuzzScratchDir();

// Writes `size` bytes to `name` in the scratch folder, replacing the previous input of that
// name, and returns the file's path.
std::filesystem::path WriteFuzzInput(const std::uint8_t* data, std::size_t size,
                                     const std::string& name);

// Prints "fuzz finding: <what>" (with `detail`, escaped) and aborts: libFuzzer keeps the input.
[[noreturn]] void FuzzFinding(std::string_view what, std::string_view detail = {});

// Aborts unless `condition` holds: for what a parser promises of what it returns (finite values,
// counts that match).
inline void FuzzExpect(bool condition, std::string_view what) {
  if (!condition) FuzzFinding(what);
}

// Whether `message` is one line of printable text (no byte below 0x20, no DEL) naming `file`'s
// file name.
bool IsOneLineNaming(std::string_view message, const std::filesystem::path& file);

// Runs `read()`; returns true when it returned, false when it refused the input with a message
// as the rule above asks. Any other outcome is a finding.
template <typename Read>
bool ExpectReadsOrRefuses(const std::filesystem::path& file, Read&& read) {
  try {
    read();
    return true;
  } catch (const std::bad_alloc& e) {
    FuzzFinding("std::bad_alloc (an allocation sized from the file, unchecked)", e.what());
  } catch (const std::length_error& e) {
    FuzzFinding("std::length_error (a size from the file, unchecked)", e.what());
  } catch (const std::exception& e) {
    if (!IsOneLineNaming(e.what(), file))
      FuzzFinding("an error that is not one printable line naming " + file.filename().string(),
                  e.what());
    return false;
  }
}

}  // namespace avp::testing

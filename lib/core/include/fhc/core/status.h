// Exit codes and the error type of non-real-time code.
//
// Exit codes follow sysexits.h so scripts can tell a typo from a bad file from a full disk
// (DESIGN §10). Capture adds two outcomes of its own. Real-time code never throws: it
// returns status values; everything that configures, parses or loads throws fhc::Error,
// whose message names the file, key and value at fault.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace fhc {

enum class ExitCode : int {
  kOk = 0,
  kSafetyStop = 3,     ///< capture: the safety supervisor tripped (session closed properly)
  kUsage = 64,         ///< EX_USAGE: bad command line
  kDataError = 65,     ///< EX_DATAERR: input data is malformed or unusable
  kNoInput = 66,       ///< EX_NOINPUT: an input file or session does not exist
  kSoftware = 70,      ///< EX_SOFTWARE: internal error (a bug)
  kCantCreate = 73,    ///< EX_CANTCREAT: cannot create an output (exists, unwritable)
  kIoError = 74,       ///< EX_IOERR: I/O failed while reading or writing
  kConfig = 78,        ///< EX_CONFIG: a configuration file or value is invalid
  kUnavailable = 69,   ///< EX_UNAVAILABLE: a device or library is missing
  kInterrupted = 130,  ///< capture: stopped by a stop signal, whichever (128 + SIGINT)
};

/// Numeric value of an exit code, for main().
constexpr int ToInt(ExitCode code) { return static_cast<int>(code); }

/// Short name of an exit code for documentation and messages ("usage", "config", ...).
std::string_view ExitCodeName(ExitCode code);

/// Error raised by non-real-time code. The message is complete and user-facing.
class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const noexcept { return code_; }

 private:
  ExitCode code_;
};

}  // namespace fhc

#include "fhc/core/status.h"

namespace fhc {

std::string_view ExitCodeName(ExitCode code) {
  switch (code) {
    case ExitCode::kOk:
      return "ok";
    case ExitCode::kSafetyStop:
      return "safety_stop";
    case ExitCode::kUsage:
      return "usage";
    case ExitCode::kDataError:
      return "data_error";
    case ExitCode::kNoInput:
      return "no_input";
    case ExitCode::kSoftware:
      return "internal_error";
    case ExitCode::kCantCreate:
      return "cannot_create";
    case ExitCode::kIoError:
      return "io_error";
    case ExitCode::kConfig:
      return "config_error";
    case ExitCode::kUnavailable:
      return "unavailable";
    case ExitCode::kInterrupted:
      return "interrupted";
  }
  return "unknown";
}

}  // namespace fhc

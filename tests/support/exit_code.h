// What a call ended with, for the tests of refusals: the exit code of the fhc::Error it
// threw (ExitCode::kOk when it returned) and, if asked, the error's message.
#pragma once

#include <functional>
#include <string>

#include "fhc/core/status.h"

namespace fhc::testing {

inline ExitCode CodeOf(const std::function<void()>& f, std::string* message = nullptr) {
  try {
    f();
  } catch (const Error& e) {
    if (message != nullptr) *message = e.what();
    return e.code();
  }
  return ExitCode::kOk;
}

}  // namespace fhc::testing

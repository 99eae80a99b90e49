#include "fhc/cli/run.h"

#include <exception>
#include <iostream>

#include "fhc/cli/options.h"

namespace fhc::cli {

int RunTool(std::string_view tool, const std::function<ExitCode()>& body) noexcept {
  try {
    return ToInt(body());
  } catch (const Error& e) {
    PrintError(tool, e);
    return ToInt(e.code());
  } catch (const std::bad_alloc&) {
    std::cerr << tool << ": error: out of memory\n";
    return ToInt(ExitCode::kSoftware);
  } catch (const std::exception& e) {
    std::cerr << tool << ": internal error: " << e.what() << " (please report this)\n";
    return ToInt(ExitCode::kSoftware);
  } catch (...) {
    std::cerr << tool << ": internal error: unknown exception (please report this)\n";
    return ToInt(ExitCode::kSoftware);
  }
}

}  // namespace fhc::cli

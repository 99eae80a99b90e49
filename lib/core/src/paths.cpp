#include "fhc/core/paths.h"

#include <cstdlib>
#include <system_error>
#include <vector>

#include "fhc/core/status.h"

namespace fhc {
namespace fs = std::filesystem;

namespace {

bool LooksLikeDataRoot(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "configs", ec) && fs::is_directory(dir / "data", ec);
}

fs::path ExecutableDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe.parent_path();
}

}  // namespace

fs::path DataRoot() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("FHC_DATA_DIR"); env != nullptr && *env != '\0') {
    candidates.emplace_back(env);
  }
  const fs::path exe_dir = ExecutableDir();
  if (!exe_dir.empty()) candidates.push_back(exe_dir.parent_path() / FHC_INSTALL_DATADIR_REL);
  candidates.emplace_back(FHC_SOURCE_DIR);
  candidates.emplace_back(FHC_INSTALL_DATADIR_ABS);
  for (const fs::path& c : candidates) {
    if (LooksLikeDataRoot(c)) return c;
  }
  std::string looked;
  for (const fs::path& c : candidates) looked += "\n  " + c.string();
  throw Error(ExitCode::kNoInput,
              "cannot find fhc's shipped configs and data (set FHC_DATA_DIR); looked in:" + looked);
}

fs::path ResolveShipped(const std::string& reference, const std::string& subdir,
                        const std::string& extension) {
  std::error_code ec;
  if (fs::exists(reference, ec)) return fs::path(reference);
  const bool plain_name = fs::path(reference).parent_path().empty();
  if (plain_name) {
    const fs::path base = DataRoot() / subdir;
    if (fs::exists(base / reference, ec)) return base / reference;
    if (!extension.empty() && fs::exists(base / (reference + extension), ec)) {
      return base / (reference + extension);
    }
    throw Error(ExitCode::kNoInput,
                "'" + reference + "' is neither a file nor a shipped entry in " + (base).string());
  }
  throw Error(ExitCode::kNoInput, "'" + reference + "': no such file");
}

void RequireRegularFile(const fs::path& path, ExitCode code, std::string_view what) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);  // stat(2): does not open a FIFO
  if (ec || !fs::exists(status) || fs::is_regular_file(status)) return;
  const char* kind = fs::is_directory(status)                                     ? "a directory"
                     : fs::is_fifo(status)                                        ? "a FIFO"
                     : fs::is_socket(status)                                      ? "a socket"
                     : fs::is_block_file(status) || fs::is_character_file(status) ? "a device"
                                                                                  : "not a file";
  throw Error(code, path.string() + ": is " + kind + ", not " + std::string(what));
}

}  // namespace fhc

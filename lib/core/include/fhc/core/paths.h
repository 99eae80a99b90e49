// Where tools find their shipped configs and data: an installed tool looks in
// <prefix>/share/fhc, a tool run from the build tree looks in the source tree. The
// environment variable FHC_DATA_DIR overrides both (a lab's own copy of configs/).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "fhc/core/status.h"

namespace fhc {

/// The directory that holds configs/ and data/. Throws fhc::Error (kNoInput) naming every
/// place it looked when none exists.
std::filesystem::path DataRoot();

/// Resolve a user-given config/data reference. An existing path (absolute or relative to
/// the working directory) is returned as is; otherwise it is looked up under
/// DataRoot()/subdir, also with `extension` appended (e.g. "excitation" ->
/// configs/exercises/excitation.yaml). Throws fhc::Error (kNoInput) when nothing matches.
std::filesystem::path ResolveShipped(const std::string& reference, const std::string& subdir,
                                     const std::string& extension = "");

/// Refuse at once, with `code`, an input that exists but is not a regular file (a directory,
/// a FIFO that would block the reader forever, a device, a socket): "PATH: is a FIFO, not
/// WHAT". A missing path is left to the caller (its own kNoInput message).
void RequireRegularFile(const std::filesystem::path& path, ExitCode code, std::string_view what);

}  // namespace fhc

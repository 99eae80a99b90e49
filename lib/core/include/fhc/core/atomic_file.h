// Whole-or-absent output files: the text goes to `target`.tmp, is synced and renamed over
// `target`, so a reader (or a crash) sees the old file or the new one, never a part.
//
// Safe in a directory others can write to: the temporary is created with
// O_CREAT | O_EXCL | O_NOFOLLOW, so a symlink planted at the temporary name is never
// followed (it is removed — the link, not what it points to — and the create retried once),
// and rename(2) replaces a symlink planted at `target` itself instead of writing through it.
#pragma once

#include <filesystem>
#include <string_view>

#include "fhc/core/status.h"

namespace fhc {

/// Replace `target` atomically with `text`: write `target`.tmp, fsync it, rename it over
/// `target`, fsync the directory. On failure the temporary is removed and fhc::Error(`code`;
/// kCantCreate when the temporary cannot be created) names the file, the step and the
/// system's reason.
void WriteFileAtomically(const std::filesystem::path& target, std::string_view text,
                         ExitCode code = ExitCode::kIoError);

}  // namespace fhc

// A cohort manifest: the sessions of a cohort in one CSV file, instead of positional
// sessions on every command line.
//
//   session,subject,plant,tags
//   p01/day1,P01,rigs/rig1/plant.yaml,baseline
//   p01/day2,P01,rigs/rig1/plant.yaml,"week 2;after"
//
// A header row names the columns, in any order: `session` (required: the session
// directory), `subject` (the subject id, as config subject.id: at most 64 letters, digits,
// '_', '-', '.'), `plant` (a plant.yaml fitted by fhc-fit, for closed replay), `tags` (free
// labels separated by ';'). Relative paths are resolved against the manifest's directory.
// Fields follow RFC 4180 (a field with a comma is quoted); blank lines and lines starting
// with '#' are skipped.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace fhc::experiment {

struct ManifestEntry {
  std::filesystem::path session;  ///< resolved against the manifest's directory
  std::string subject;            ///< "" when the column is absent or empty
  std::filesystem::path plant;    ///< resolved; empty when absent
  std::vector<std::string> tags;
  std::size_t line = 0;  ///< where the row is in the file (1-based)
};

/// The rows of manifest `file`. Missing file, or a row's session or (kInputs) plant that does
/// not exist: fhc::Error(kNoInput) naming file:line. No header, no `session` column, an unknown
/// or repeated column (with the nearest name), a row with another number of fields, an
/// empty session, a bad subject, the same session twice, no rows: kDataError naming
/// file:line.
/// What a row's `plant` is to the reader: a fitted plant it runs on (must exist: fhc-replay,
/// fhc-tune), or the plant.yaml it writes (fhc-fit --manifest: need not exist yet).
enum class ManifestPlants { kInputs, kOutputs };

std::vector<ManifestEntry> ReadManifest(const std::filesystem::path& file,
                                        ManifestPlants plants = ManifestPlants::kInputs);

/// A row's subject applied to the session it names: `recorded_id` (the session's config
/// subject.id) takes `listed` when it has none; a session recorded with another subject is
/// refused (kDataError naming `session` and both ids) rather than mislabelled. An empty
/// `listed` changes nothing. fhc-replay and fhc-tune share the rule.
void ApplyListedSubject(const std::string& listed, const std::filesystem::path& session,
                        std::string& recorded_id);

}  // namespace fhc::experiment

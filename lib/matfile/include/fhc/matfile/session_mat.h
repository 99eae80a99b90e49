// A recorded session as one MATLAB v7.3 .mat file (HDF5-based, so sessions of any length fit),
// for MATLAB and Octave users. Layout (S = load(FILE) in MATLAB gives S.t, S.r1_q1, ...):
//
//   <column>   one variable per samples.csv column, N×1, in the file's order: double for real
//              columns (SI, NaN where the column allows it), int64 for integer columns
//   units      struct: units.<column> = the column's unit (char; '' when dimensionless)
//   meaning    struct: meaning.<column> = what the column holds
//   events     struct: count; when count > 0 also t (count×1 s), kind (count×L char, rows
//              padded with blanks) and detail.e1 … detail.eN, each a struct of that event's
//              detail (numbers as double, other values as char)
//   config     struct: the session's resolved config (maps → structs, sequences of numbers →
//              row vectors, other sequences → structs item1 … itemN, numbers → double,
//              true/false → logical, other scalars → char)
//   metadata   struct: tool, tool_version, start_time_utc, end_time_utc, backend, rate_hz,
//              status, samples, sim_truth, truncated_last_row, summary (struct),
//              config_yaml (the resolved config as YAML text, nothing lost to the conversion)
//
// Char data is UTF-16 as MATLAB stores it. Keys that are not MATLAB identifiers are made
// valid as matlab.lang.makeValidName does (invalid characters → '_', a leading non-letter
// gets an 'x' prefix, 63 characters at most; a clash gets a suffix _2, _3, ...).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "fhc/session/session.h"

namespace fhc::matfile {

struct MatExportStats {
  std::size_t rows = 0;  ///< rows in the file (= metadata.samples)
  std::size_t columns = 0;
  std::size_t events = 0;
  bool truncated_last_row = false;    ///< an incomplete last row of samples.csv was dropped
  std::vector<std::string> warnings;  ///< the session reader's (unfinished session, dropped row)
};

struct MatExportOptions {
  std::size_t read_chunk_rows = 4096;    ///< records read from samples.csv at a time
  std::size_t write_chunk_rows = 16384;  ///< rows appended to every column at a time
};

/// Streams session `dir` (samples.csv or samples.csv.gz) to `target` (v7.3): records are
/// read through session::SampleReader `read_chunk_rows` at a time, every column buffers
/// `write_chunk_rows` rows and is appended to its variable when full, all columns side by
/// side. Memory: read_chunk_rows records + write_chunk_rows rows per column, whatever the
/// session's length. The file is written under a temporary name in the same directory and
/// renamed into place when complete: `target` is whole or untouched. Errors: the reader's
/// (kNoInput, kDataError: a corrupt row anywhere leaves no file), kCantCreate (the temporary
/// cannot be created), kIoError (a write or the rename fails; the temporary is removed),
/// kSoftware (matio refuses a variable).
MatExportStats ExportSessionMat(const std::filesystem::path& dir,
                                const std::filesystem::path& target,
                                const MatExportOptions& options = {});

/// The same from a session already in memory, columns appended `chunk_rows` at a time.
MatExportStats WriteSessionMat(const session::Session& session, const std::filesystem::path& target,
                               std::size_t chunk_rows = 16384);

/// A MATLAB identifier made from `key` (see the header comment).
std::string MatlabName(std::string_view key);

}  // namespace fhc::matfile

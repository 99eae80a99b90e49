// gzip-compressed samples: a session directory may hold samples.csv.gz (RFC 1952, the same
// CSV text compressed) instead of samples.csv. ReadSession reads either; a directory with
// both is ambiguous and refused. A session is compressed after it is closed, so a recorder
// that is killed leaves a plain samples.csv whose truncated last row the reader accepts.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace fhc::session {

inline constexpr std::string_view kSamplesCsvGz = "samples.csv.gz";

/// The samples file of session `dir`: samples.csv or samples.csv.gz, whichever exists
/// (samples.csv when neither does, for the reader's "cannot open" message). Both:
/// fhc::Error(kDataError) naming the two.
std::filesystem::path SamplesFile(const std::filesystem::path& dir);

/// Whether `bytes` begin with the gzip magic number (1f 8b).
bool IsGzip(std::string_view bytes);

/// The text a gzip stream (one member or several, concatenated) holds. A stream that ends
/// early (truncated) or fails its checks (corrupt data, bad CRC or length): fhc::Error
/// (kDataError) naming `file` and what is wrong.
std::string InflateGzip(std::string_view bytes, const std::filesystem::path& file);

/// `text` gzip-compressed at level 1 (on a 20 s samples.csv: 2.9× smaller in 0.16 s CPU;
/// level 6 gains 15 % more for 5× the time).
std::string DeflateGzip(std::string_view text);

/// Replaces session `dir`'s samples.csv by samples.csv.gz (written atomically, then the
/// plain file removed); returns the compressed size in bytes. No samples.csv: nothing is
/// done, 0. Failures: fhc::Error(kIoError) naming the file.
std::uintmax_t CompressSamples(const std::filesystem::path& dir);

}  // namespace fhc::session

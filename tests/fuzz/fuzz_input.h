// Shared by the parser fuzz harnesses: the input bytes become the files a parser reads (the
// parsers take paths, as the tools do), in one scratch directory per process, and an input
// may carry several files separated by a marker line.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace fhc::fuzz {

/// The process's scratch directory (created on first use under $TMPDIR or /tmp; libFuzzer
/// runs one input at a time per process, so files are simply overwritten).
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::filesystem::path base = tmp && *tmp ? tmp : "/tmp";
    std::string pattern = (base / "fhc-fuzz-XXXXXX").string();
    if (!mkdtemp(pattern.data())) std::abort();
    return std::filesystem::path(pattern);
  }();
  return dir;
}

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// The parts of `text` between lines equal to `marker` (at most `max_parts`: the last part
/// keeps any further markers).
inline std::vector<std::string_view> SplitParts(std::string_view text, std::string_view marker,
                                                std::size_t max_parts) {
  std::vector<std::string_view> parts;
  const std::string sep = "\n" + std::string(marker) + "\n";
  while (parts.size() + 1 < max_parts) {
    const std::size_t at = text.find(sep);
    if (at == std::string_view::npos) break;
    parts.push_back(text.substr(0, at + 1));
    text.remove_prefix(at + sep.size());
  }
  parts.push_back(text);
  return parts;
}

/// Writes `bytes` to ScratchDir()/name (replacing it) and returns the path.
inline std::filesystem::path WriteFile(const std::string& name, std::string_view bytes) {
  const std::filesystem::path path = ScratchDir() / name;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) std::abort();
  return path;
}

/// Removes ScratchDir()/name when it exists (a part absent from an input).
inline void RemoveFile(const std::string& name) {
  std::error_code ec;
  std::filesystem::remove(ScratchDir() / name, ec);
}

}  // namespace fhc::fuzz

#include "fhc/core/status.h"

namespace fhc::fuzz {

/// Runs `parse`; a rejection must be an fhc::Error with a user-facing code (a data, input,
/// config or usage error). Anything else escaping a parser, or a rejection reported as an
/// internal error, is a defect: abort so the fuzzer records the input.
template <class F>
void ExpectCleanRejection(F&& parse) {
  try {
    parse();
  } catch (const Error& e) {
    if (std::getenv("FHC_FUZZ_VERBOSE")) std::fprintf(stderr, "rejected: %s\n", e.what());
    if (e.code() == ExitCode::kSoftware) {
      std::fprintf(stderr, "internal error on malformed input: %s\n", e.what());
      std::abort();
    }
  }
}

}  // namespace fhc::fuzz

#include "fhc/session/compressed_samples.h"

#include <zlib.h>

#include <fstream>
#include <sstream>

#include "fhc/core/atomic_file.h"
#include "fhc/core/status.h"
#include "fhc/session/session.h"

namespace fhc::session {
namespace fs = std::filesystem;

namespace {

// windowBits 15 with +16: a gzip wrapper (header and CRC-32 trailer), not zlib's.
constexpr int kGzipWindowBits = 15 + 16;
constexpr std::size_t kChunk = 1 << 16;

std::string ZlibMessage(const z_stream& z, int code) {
  return z.msg != nullptr ? std::string(z.msg) : "zlib error " + std::to_string(code);
}

}  // namespace

fs::path SamplesFile(const fs::path& dir) {
  const fs::path plain = dir / kSamplesCsv;
  const fs::path gz = dir / kSamplesCsvGz;
  std::error_code ec;
  const bool has_plain = fs::exists(fs::symlink_status(plain, ec));
  const bool has_gz = fs::exists(fs::symlink_status(gz, ec));
  if (has_plain && has_gz) {
    throw Error(ExitCode::kDataError, dir.string() + ": holds both " + std::string(kSamplesCsv) +
                                          " and " + std::string(kSamplesCsvGz) +
                                          ": ambiguous, remove the one that is not the session's");
  }
  return has_gz ? gz : plain;
}

bool IsGzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f &&
         static_cast<unsigned char>(bytes[1]) == 0x8b;
}

std::string InflateGzip(std::string_view bytes, const fs::path& file) {
  if (!IsGzip(bytes)) {
    throw Error(ExitCode::kDataError, file.string() + ": not gzip data (no gzip header)");
  }
  z_stream z{};
  if (inflateInit2(&z, kGzipWindowBits) != Z_OK) {
    throw Error(ExitCode::kSoftware, file.string() + ": cannot start zlib");
  }
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&z};
  std::string text;
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  int code = Z_OK;
  // Members one after another (as `cat a.gz b.gz` makes); each must reach its end.
  while (true) {
    const std::size_t old = text.size();
    text.resize(old + kChunk);
    z.next_out = reinterpret_cast<Bytef*>(text.data() + old);
    z.avail_out = static_cast<uInt>(kChunk);
    code = inflate(&z, Z_NO_FLUSH);
    text.resize(old + kChunk - z.avail_out);
    if (code == Z_STREAM_END) {
      if (z.avail_in == 0) break;
      if (inflateReset(&z) != Z_OK) break;
      continue;
    }
    if (code == Z_BUF_ERROR && z.avail_in == 0) {
      throw Error(ExitCode::kDataError,
                  file.string() + ": truncated gzip data (the stream ends after " +
                      std::to_string(text.size()) + " bytes of text, before its trailer)");
    }
    if (code != Z_OK && code != Z_BUF_ERROR) {
      throw Error(ExitCode::kDataError,
                  file.string() + ": corrupt gzip data (" + ZlibMessage(z, code) + ")");
    }
  }
  return text;
}

std::string DeflateGzip(std::string_view text) {
  z_stream z{};
  if (deflateInit2(&z, Z_BEST_SPEED, Z_DEFLATED, kGzipWindowBits, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw Error(ExitCode::kSoftware, "cannot start zlib");
  }
  struct End {
    z_stream* z;
    ~End() { deflateEnd(z); }
  } end{&z};
  std::string out(deflateBound(&z, static_cast<uLong>(text.size())), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  z.avail_in = static_cast<uInt>(text.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  if (deflate(&z, Z_FINISH) != Z_STREAM_END) {
    throw Error(ExitCode::kSoftware, "zlib: deflate did not finish within its bound");
  }
  out.resize(out.size() - z.avail_out);
  return out;
}

std::uintmax_t CompressSamples(const fs::path& dir) {
  const fs::path plain = dir / kSamplesCsv;
  std::error_code ec;
  if (!fs::exists(plain, ec)) return 0;
  std::ifstream in(plain, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) throw Error(ExitCode::kIoError, plain.string() + ": cannot read");
  const std::string gz = DeflateGzip(text.str());
  WriteFileAtomically(dir / kSamplesCsvGz, gz);
  fs::remove(plain, ec);
  if (ec) throw Error(ExitCode::kIoError, plain.string() + ": cannot remove: " + ec.message());
  return gz.size();
}

}  // namespace fhc::session

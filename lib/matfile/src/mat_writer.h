// A thin RAII layer over matio for the v7.3 writer: variables are built as a tree of
// MatValue and converted to matvar_t only when written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace fhc::matfile::internal {

struct MatStruct;

/// A MATLAB value: double matrix (rows × cols, column-major), logical scalar, char row
/// (UTF-8 in, UTF-16 in the file), char matrix (rows padded with blanks), or scalar struct.
struct MatDoubles {
  std::size_t rows = 1, cols = 1;
  std::vector<double> values;
};
struct MatLogical {
  bool value = false;
};
struct MatChars {
  std::vector<std::string> rows;  ///< one row: a char row vector; several: a char matrix
};
using MatValue = std::variant<MatDoubles, MatLogical, MatChars, std::shared_ptr<MatStruct>>;

/// Fields in insertion order; Add makes the name a valid, unique MATLAB identifier.
struct MatStruct {
  std::vector<std::pair<std::string, MatValue>> fields;
  void Add(std::string_view name, MatValue value);
};

MatValue Scalar(double v);
MatValue Chars(std::string_view utf8);

/// An open v7.3 file. Throws fhc::Error(kCantCreate) when matio cannot create it.
class MatFile {
 public:
  explicit MatFile(const std::filesystem::path& path);
  ~MatFile();
  MatFile(const MatFile&) = delete;
  MatFile& operator=(const MatFile&) = delete;

  /// Writes a top-level variable.
  void Write(const std::string& name, const MatValue& value);
  /// Appends rows to the N×1 column `name` (created by the first call, with an unlimited
  /// first dimension). Appends to different columns may alternate: matio opens the
  /// column's HDF5 dataset by name, extends it and writes the new rows as a hyperslab.
  void AppendDoubles(const std::string& name, std::span<const double> rows);
  void AppendInt64(const std::string& name, std::span<const std::int64_t> rows);
  /// Closes the file (flushing it); throws fhc::Error(kIoError) when that fails.
  void Close();

 private:
  void Append(const std::string& name, int class_type, int data_type, const void* data,
              std::size_t n);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// UTF-8 → UTF-16 code units (invalid bytes become U+FFFD).
std::vector<std::uint16_t> Utf16(std::string_view utf8);

}  // namespace fhc::matfile::internal

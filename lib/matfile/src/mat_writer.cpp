#include "mat_writer.h"

#include <matio.h>

#include <algorithm>
#include <cstring>

#include "fhc/core/status.h"
#include "fhc/matfile/session_mat.h"

namespace fhc::matfile::internal {
namespace {

struct VarDeleter {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using VarPtr = std::unique_ptr<matvar_t, VarDeleter>;

VarPtr Checked(matvar_t* v, const std::string& what) {
  if (v == nullptr) throw Error(ExitCode::kSoftware, "matio cannot create the variable " + what);
  return VarPtr(v);
}

VarPtr ToMatvar(const char* name, const MatValue& value, const std::string& where);

VarPtr CharsVar(const char* name, const MatChars& c, const std::string& where) {
  std::vector<std::vector<std::uint16_t>> rows;
  std::size_t width = 0;
  for (const std::string& r : c.rows) {
    rows.push_back(Utf16(r));
    width = std::max(width, rows.back().size());
  }
  const std::size_t n = rows.size();
  std::vector<std::uint16_t> data(n * width, u' ');
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < rows[i].size(); ++j) data[j * n + i] = rows[i][j];
  }
  size_t dims[2] = {width == 0 ? 0 : n, width};
  return Checked(Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT16, 2, dims,
                               data.empty() ? nullptr : data.data(), 0),
                 where);
}

VarPtr StructVar(const char* name, const MatStruct& s, const std::string& where) {
  std::vector<const char*> names;
  for (const auto& f : s.fields) names.push_back(f.first.c_str());
  size_t dims[2] = {1, 1};
  VarPtr v = Checked(Mat_VarCreateStruct(name, 2, dims, names.empty() ? nullptr : names.data(),
                                         static_cast<unsigned>(names.size())),
                     where);
  for (const auto& [field, value] : s.fields) {
    VarPtr child = ToMatvar(nullptr, value, where + "." + field);
    if (Mat_VarSetStructFieldByName(v.get(), field.c_str(), 0, child.get()) != nullptr) {
      throw Error(ExitCode::kSoftware, "matio cannot set the field " + where + "." + field);
    }
    child.release();  // owned by the struct now
  }
  return v;
}

VarPtr ToMatvar(const char* name, const MatValue& value, const std::string& where) {
  if (const auto* d = std::get_if<MatDoubles>(&value)) {
    size_t dims[2] = {d->rows, d->cols};
    return Checked(Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                                 const_cast<double*>(d->values.data()), 0),
                   where);
  }
  if (const auto* b = std::get_if<MatLogical>(&value)) {
    size_t dims[2] = {1, 1};
    std::uint8_t v = b->value ? 1 : 0;
    return Checked(Mat_VarCreate(name, MAT_C_UINT8, MAT_T_UINT8, 2, dims, &v, MAT_F_LOGICAL),
                   where);
  }
  if (const auto* c = std::get_if<MatChars>(&value)) return CharsVar(name, *c, where);
  return StructVar(name, *std::get<std::shared_ptr<MatStruct>>(value), where);
}

}  // namespace

void MatStruct::Add(std::string_view name, MatValue value) {
  const std::string base = MatlabName(name);
  std::string unique = base;
  for (int k = 2;; ++k) {
    const bool taken =
        std::any_of(fields.begin(), fields.end(), [&](const auto& f) { return f.first == unique; });
    if (!taken) break;
    const std::string suffix = "_" + std::to_string(k);
    unique = base.substr(0, 63 - suffix.size()) + suffix;
  }
  fields.emplace_back(unique, std::move(value));
}

MatValue Scalar(double v) { return MatDoubles{1, 1, {v}}; }
MatValue Chars(std::string_view utf8) { return MatChars{{std::string(utf8)}}; }

std::vector<std::uint16_t> Utf16(std::string_view s) {
  std::vector<std::uint16_t> out;
  out.reserve(s.size());
  std::size_t i = 0;
  while (i < s.size()) {
    const auto b = static_cast<unsigned char>(s[i]);
    const int len = b < 0x80 ? 1 : (b >> 5) == 6 ? 2 : (b >> 4) == 14 ? 3 : (b >> 3) == 30 ? 4 : 0;
    char32_t cp = len == 1 ? b : len == 2 ? (b & 0x1F) : len == 3 ? (b & 0x0F) : (b & 0x07);
    bool ok = len > 0 && i + len <= s.size();
    for (int k = 1; ok && k < len; ++k) {
      const auto c = static_cast<unsigned char>(s[i + k]);
      ok = (c >> 6) == 2;
      cp = (cp << 6) | (c & 0x3F);
    }
    if (!ok || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    i += len;
    if (cp >= 0x10000) {
      cp -= 0x10000;
      out.push_back(static_cast<std::uint16_t>(0xD800 + (cp >> 10)));
      out.push_back(static_cast<std::uint16_t>(0xDC00 + (cp & 0x3FF)));
    } else {
      out.push_back(static_cast<std::uint16_t>(cp));
    }
  }
  return out;
}

struct MatFile::Impl {
  mat_t* mat = nullptr;
  std::filesystem::path path;
};

MatFile::MatFile(const std::filesystem::path& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT73);
  if (impl_->mat == nullptr) {
    throw Error(ExitCode::kCantCreate, path.string() + ": matio cannot create a v7.3 .mat file");
  }
}

MatFile::~MatFile() {
  if (impl_->mat != nullptr) Mat_Close(impl_->mat);
}

void MatFile::Write(const std::string& name, const MatValue& value) {
  VarPtr v = ToMatvar(name.c_str(), value, name);
  if (Mat_VarWrite(impl_->mat, v.get(), MAT_COMPRESSION_NONE) != 0) {
    throw Error(ExitCode::kIoError,
                impl_->path.string() + ": writing the variable " + name + " failed (matio/HDF5)");
  }
}

void MatFile::Append(const std::string& name, int class_type, int data_type, const void* data,
                     std::size_t n) {
  size_t dims[2] = {n, 1};
  VarPtr v = Checked(Mat_VarCreate(name.c_str(), static_cast<matio_classes>(class_type),
                                   static_cast<matio_types>(data_type), 2, dims,
                                   const_cast<void*>(data), MAT_F_DONT_COPY_DATA),
                     name);
  // Rows are MATLAB's first dimension: append along dimension 1.
  if (Mat_VarWriteAppend(impl_->mat, v.get(), MAT_COMPRESSION_NONE, 1) != 0) {
    throw Error(ExitCode::kIoError,
                impl_->path.string() + ": appending rows to " + name + " failed (matio/HDF5)");
  }
}

void MatFile::AppendDoubles(const std::string& name, std::span<const double> rows) {
  Append(name, MAT_C_DOUBLE, MAT_T_DOUBLE, rows.data(), rows.size());
}

void MatFile::AppendInt64(const std::string& name, std::span<const std::int64_t> rows) {
  Append(name, MAT_C_INT64, MAT_T_INT64, rows.data(), rows.size());
}

void MatFile::Close() {
  mat_t* m = impl_->mat;
  impl_->mat = nullptr;
  if (Mat_Close(m) != 0) {
    throw Error(ExitCode::kIoError, impl_->path.string() + ": closing the .mat file failed");
  }
}

}  // namespace fhc::matfile::internal

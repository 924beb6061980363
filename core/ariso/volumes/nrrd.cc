#include "ariso/volumes/nrrd.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

using io_internal::InflateSamples;
using io_internal::InputFile;
using io_internal::OutputFile;
using io_internal::Quote;
using io_internal::ReadProgress;
using io_internal::SampleBuffer;
using io_internal::TruncatedError;
using io_internal::WithPath;

constexpr size_t kMaxLineBytes = size_t{16} << 20;
constexpr int64_t kMaxHeaderBytes = int64_t{64} << 20;
constexpr int64_t kMaxDataFiles = int64_t{1} << 20;

enum class Encoding { kRaw, kGzip };

// A "field: value" line of the header.
struct Field {
  std::string value;
  int line = 0;
};

// The header as written: fields by lower-case name, the file names after
// "data file: LIST", and where attached data begins (-1: the header ran to
// the end of the file).
struct HeaderText {
  std::map<std::string, Field> fields;
  std::vector<std::string> list_files;
  int64_t data_offset = -1;
};

// What the header means for reading.
struct Layout {
  std::vector<int64_t> sizes;  // every axis of the file
  ScalarType type = ScalarType::kUint8;
  Encoding encoding = Encoding::kRaw;
  bool big_endian = false;
  std::vector<double> spacing;  // per axis
  std::vector<double> origin;   // per axis
  int64_t line_skip = 0;
  int64_t byte_skip = 0;
  std::vector<std::string> data_files;  // resolved paths; empty: attached
  int64_t data_offset = 0;              // attached only
  int64_t bytes = 0;                    // all samples
};

std::vector<absl::string_view> Tokens(const std::string& value) {
  return absl::StrSplit(value, absl::ByAnyChar(" \t"), absl::SkipEmpty());
}

std::optional<int64_t> ParseInt(absl::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  int64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return std::nullopt;
  return v;
}

std::optional<double> ParseDouble(absl::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return std::nullopt;
  return v;
}

absl::Status FieldError(const Field& field, absl::string_view name, absl::string_view problem) {
  return absl::InvalidArgumentError(absl::StrCat("line ", field.line, ": '", name, "' ", problem));
}

const Field* Find(const HeaderText& h, std::initializer_list<const char*> names) {
  for (const char* name : names) {
    if (auto it = h.fields.find(name); it != h.fields.end()) return &it->second;
  }
  return nullptr;
}

// Reads the magic, the fields and (after "data file: LIST") the file names.
absl::StatusOr<HeaderText> ReadHeaderText(InputFile& file) {
  if (file.size() == 0) return absl::InvalidArgumentError("file is empty, not a NRRD file");
  std::array<char, 8> magic{};
  ARISO_ASSIGN_OR_RETURN(const int64_t got, file.Read(magic.data(), 8));
  const absl::string_view start(magic.data(), static_cast<size_t>(got));
  if (!absl::StartsWith(start, "NRRD")) {
    return absl::InvalidArgumentError(
        absl::StrCat("not a NRRD file: it starts with ", Quote(start), " instead of NRRD000x"));
  }
  ARISO_RETURN_IF_ERROR(file.Seek(0));
  std::string line;
  ARISO_RETURN_IF_ERROR(file.ReadLine(line, 64).status());
  if (line.size() != 8 || !absl::StartsWith(line, "NRRD000") || line[7] < '1' || line[7] > '5') {
    return absl::InvalidArgumentError(
        absl::StrCat("unsupported NRRD magic ", Quote(line), " (expected NRRD0001 ... NRRD0005)"));
  }
  HeaderText h;
  int line_no = 1;
  while (true) {
    ARISO_ASSIGN_OR_RETURN(const bool more, file.ReadLine(line, kMaxLineBytes));
    if (!more) return h;
    ++line_no;
    if (file.position() > kMaxHeaderBytes) {
      return absl::InvalidArgumentError(absl::StrCat("header longer than ", kMaxHeaderBytes, " bytes"));
    }
    if (line.empty()) {
      h.data_offset = file.position();
      return h;
    }
    if (line[0] == '#') continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) {
      return absl::InvalidArgumentError(absl::StrCat("line ", line_no, ": expected 'field: value', got ", Quote(line)));
    }
    if (colon + 1 < line.size() && line[colon + 1] == '=') continue;  // key:=value
    const std::string name = absl::AsciiStrToLower(absl::StripAsciiWhitespace(line.substr(0, colon)));
    Field field{std::string(absl::StripAsciiWhitespace(line.substr(colon + 1))), line_no};
    const bool list = (name == "data file" || name == "datafile") &&
                      (field.value == "LIST" || absl::StartsWith(field.value, "LIST "));
    h.fields[name] = std::move(field);
    if (!list) continue;
    // The rest of the header names the data files, one a line.
    while (true) {
      ARISO_ASSIGN_OR_RETURN(const bool name_line, file.ReadLine(line, kMaxLineBytes));
      if (!name_line || line.empty()) return h;
      if (static_cast<int64_t>(h.list_files.size()) >= kMaxDataFiles) {
        return absl::InvalidArgumentError(absl::StrCat("'data file: LIST' names more than ", kMaxDataFiles, " files"));
      }
      h.list_files.push_back(line);
    }
  }
}

// "(1,0,0.5)" parsed from text[pos...], advancing pos; nullopt for "none".
absl::StatusOr<std::optional<std::vector<double>>> ParseVector(absl::string_view text, size_t& pos) {
  while (pos < text.size() && absl::ascii_isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  if (absl::StartsWithIgnoreCase(text.substr(pos), "none")) {
    pos += 4;
    return std::optional<std::vector<double>>();
  }
  if (pos >= text.size() || text[pos] != '(') return absl::InvalidArgumentError("expected '(x,y,z)' or 'none'");
  const size_t close = text.find(')', pos);
  if (close == absl::string_view::npos) return absl::InvalidArgumentError("missing ')'");
  std::vector<double> v;
  for (absl::string_view part : absl::StrSplit(text.substr(pos + 1, close - pos - 1), ',')) {
    const auto x = ParseDouble(absl::StripAsciiWhitespace(part));
    if (!x) return absl::InvalidArgumentError(absl::StrCat("vector component ", Quote(part), " is not a number"));
    v.push_back(*x);
  }
  pos = close + 1;
  return std::optional<std::vector<double>>(std::move(v));
}

absl::StatusOr<std::vector<std::optional<std::vector<double>>>> ParseVectors(absl::string_view text) {
  std::vector<std::optional<std::vector<double>>> out;
  size_t pos = 0;
  while (true) {
    while (pos < text.size() && absl::ascii_isspace(static_cast<unsigned char>(text[pos]))) ++pos;
    if (pos >= text.size()) return out;
    ARISO_ASSIGN_OR_RETURN(auto v, ParseVector(text, pos));
    out.push_back(std::move(v));
  }
}

// Per-axis numbers ("spacings", "axis mins"); nan allowed.
absl::StatusOr<std::vector<double>> ParseAxisDoubles(const Field& field, absl::string_view name, int dimension) {
  const auto tokens = Tokens(field.value);
  if (static_cast<int>(tokens.size()) != dimension) {
    return FieldError(field, name, absl::StrCat("has ", tokens.size(), " values but 'dimension' is ", dimension));
  }
  std::vector<double> out;
  for (absl::string_view t : tokens) {
    const auto v = ParseDouble(t);
    if (!v) return FieldError(field, name, absl::StrCat("value ", Quote(t), " is not a number"));
    out.push_back(*v);
  }
  return out;
}

// Kinds that describe a per-voxel component axis (vectors, colors, tensors).
bool IsComponentKind(absl::string_view kind) {
  static constexpr std::array<absl::string_view, 9> kScalarKinds = {"domain", "space",  "time", "???",  "none",
                                                                    "list",   "scalar", "stub", "point"};
  for (absl::string_view k : kScalarKinds) {
    if (absl::EqualsIgnoreCase(kind, k)) return false;
  }
  return true;
}

// Expands "slice%03d.raw" with one integer conversion.
absl::StatusOr<std::string> FormatName(absl::string_view format, int64_t value) {
  std::string out;
  bool used = false;
  for (size_t i = 0; i < format.size(); ++i) {
    if (format[i] != '%') {
      out.push_back(format[i]);
      continue;
    }
    if (i + 1 < format.size() && format[i + 1] == '%') {
      out.push_back('%');
      ++i;
      continue;
    }
    size_t j = i + 1;
    const bool zero = j < format.size() && format[j] == '0';
    if (zero) ++j;
    size_t width = 0;
    while (j < format.size() && absl::ascii_isdigit(static_cast<unsigned char>(format[j]))) {
      width = width * 10 + static_cast<size_t>(format[j] - '0');
      ++j;
    }
    if (used || j >= format.size() || (format[j] != 'd' && format[j] != 'i' && format[j] != 'u') || width > 64) {
      return absl::InvalidArgumentError(
          absl::StrCat("data file format ", Quote(format), " must hold exactly one %d, %0Nd, %i or %u"));
    }
    const uint64_t magnitude = value < 0 ? 0 - static_cast<uint64_t>(value) : static_cast<uint64_t>(value);
    const std::string digits = std::to_string(magnitude);
    const std::string sign = value < 0 ? "-" : "";
    const size_t length = digits.size() + sign.size();
    const std::string pad(width > length ? width - length : 0, zero ? '0' : ' ');
    absl::StrAppend(&out, zero ? sign : pad, zero ? pad : sign, digits);
    used = true;
    i = j;
  }
  if (!used) {
    return absl::InvalidArgumentError(absl::StrCat("data file format ", Quote(format), " has no %d conversion"));
  }
  return out;
}

// The data file names and how many axes each file holds.
struct DataFiles {
  std::vector<std::string> names;
  int subdim = 0;
};

absl::StatusOr<DataFiles> ParseDataFiles(const HeaderText& h, const Field& field, int dimension) {
  const auto tokens = Tokens(field.value);
  DataFiles files;
  files.subdim = dimension - 1;
  auto parse_subdim = [&](absl::string_view t) -> absl::Status {
    const auto v = ParseInt(t);
    if (!v || *v < 1 || *v > dimension) {
      return FieldError(field, "data file", absl::StrCat("sub-dimension ", Quote(t), " must be 1 ... ", dimension));
    }
    files.subdim = static_cast<int>(*v);
    return absl::OkStatus();
  };
  if (!tokens.empty() && tokens[0] == "LIST") {
    if (tokens.size() > 2) return FieldError(field, "data file", "expects 'LIST [subdim]'");
    if (tokens.size() == 2) ARISO_RETURN_IF_ERROR(parse_subdim(tokens[1]));
    if (h.list_files.empty()) return FieldError(field, "data file", "is LIST but no file names follow");
    files.names = h.list_files;
    return files;
  }
  const bool format = (tokens.size() == 4 || tokens.size() == 5) && absl::StrContains(tokens[0], '%') &&
                      ParseInt(tokens[1]) && ParseInt(tokens[2]) && ParseInt(tokens[3]);
  if (!format) {
    files.names = {field.value};
    files.subdim = dimension;
    return files;
  }
  const int64_t min = *ParseInt(tokens[1]), max = *ParseInt(tokens[2]), step = *ParseInt(tokens[3]);
  if (tokens.size() == 5) ARISO_RETURN_IF_ERROR(parse_subdim(tokens[4]));
  int64_t span = 0;
  if (step == 0 || __builtin_sub_overflow(max, min, &span) || span / step < 0 || span / step >= kMaxDataFiles) {
    return FieldError(field, "data file",
                      absl::StrCat("range ", min, " ", max, " ", step, " must step from min towards max, with at most ",
                                   kMaxDataFiles, " files"));
  }
  for (int64_t k = 0; k <= span / step; ++k) {
    auto name = FormatName(tokens[0], min + k * step);
    if (!name.ok()) return FieldError(field, "data file", name.status().message());
    files.names.push_back(*std::move(name));
  }
  return files;
}

absl::StatusOr<Layout> Interpret(const HeaderText& h, const std::string& header_path, int64_t max_bytes) {
  if (h.data_offset < 0 && Find(h, {"data file", "datafile"}) == nullptr) {
    return absl::DataLossError(
        "truncated: the header is not ended by a blank line and names no 'data file' (is the file cut short?)");
  }
  Layout layout;
  auto required = [&](std::initializer_list<const char*> names) -> absl::StatusOr<const Field*> {
    const Field* f = Find(h, names);
    if (f == nullptr) return absl::InvalidArgumentError(absl::StrCat("missing required field '", *names.begin(), "'"));
    return f;
  };

  ARISO_ASSIGN_OR_RETURN(const Field* dim_field, required({"dimension"}));
  const auto dim_value = ParseInt(dim_field->value);
  if (!dim_value)
    return FieldError(*dim_field, "dimension", absl::StrCat(Quote(dim_field->value), " is not an integer"));
  if (*dim_value != 3 && *dim_value != 4) {
    return FieldError(*dim_field, "dimension",
                      absl::StrCat(*dim_value, " is not supported: ariso reads 3D volumes and 4D time series"));
  }
  const int dimension = static_cast<int>(*dim_value);

  ARISO_ASSIGN_OR_RETURN(const Field* type_field, required({"type"}));
  auto type = ParseScalarType(type_field->value);
  if (!type.ok()) return FieldError(*type_field, "type", type.status().message());
  layout.type = *type;

  ARISO_ASSIGN_OR_RETURN(const Field* encoding_field, required({"encoding"}));
  const std::string encoding = absl::AsciiStrToLower(encoding_field->value);
  if (encoding == "raw") {
    layout.encoding = Encoding::kRaw;
  } else if (encoding == "gzip" || encoding == "gz") {
    layout.encoding = Encoding::kGzip;
  } else {
    return FieldError(*encoding_field, "encoding",
                      absl::StrCat(Quote(encoding_field->value), " is not supported (use raw or gzip)"));
  }

  if (const Field* f = Find(h, {"endian"})) {
    const std::string endian = absl::AsciiStrToLower(f->value);
    if (endian != "little" && endian != "big") {
      return FieldError(*f, "endian", absl::StrCat(Quote(f->value), " must be little or big"));
    }
    layout.big_endian = endian == "big";
  } else if (ScalarSize(layout.type) > 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("missing field 'endian', required for ", std::string(ScalarName(layout.type)), " samples"));
  }

  ARISO_ASSIGN_OR_RETURN(const Field* sizes_field, required({"sizes"}));
  const auto size_tokens = Tokens(sizes_field->value);
  if (static_cast<int>(size_tokens.size()) != dimension) {
    return FieldError(*sizes_field, "sizes",
                      absl::StrCat("has ", size_tokens.size(), " values but 'dimension' is ", dimension));
  }
  for (absl::string_view t : size_tokens) {
    const auto v = ParseInt(t);
    if (!v) return FieldError(*sizes_field, "sizes", absl::StrCat("value ", Quote(t), " is not an integer"));
    layout.sizes.push_back(*v);
  }
  auto bytes = io_internal::CheckedSampleBytes(layout.sizes, layout.type, max_bytes);
  if (!bytes.ok()) return FieldError(*sizes_field, "sizes", bytes.status().message());
  layout.bytes = *bytes;

  if (const Field* f = Find(h, {"kinds"})) {
    const auto kinds = Tokens(f->value);
    if (static_cast<int>(kinds.size()) != dimension) {
      return FieldError(*f, "kinds", absl::StrCat("has ", kinds.size(), " values but 'dimension' is ", dimension));
    }
    for (int a = 0; a < dimension; ++a) {
      if (IsComponentKind(kinds[a])) {
        return FieldError(*f, "kinds",
                          absl::StrCat("says axis ", a, " is ", Quote(kinds[a]),
                                       ": ariso reads scalar volumes, not per-voxel vectors, colors or tensors"));
      }
    }
  }

  // Geometry: nan marks "unknown" until MakeGrid turns it into 1 (spacing)
  // or 0 (origin).
  const double nan = std::nan("");
  layout.spacing.assign(dimension, nan);
  layout.origin.assign(dimension, nan);
  if (const Field* f = Find(h, {"spacings"})) {
    ARISO_ASSIGN_OR_RETURN(layout.spacing, ParseAxisDoubles(*f, "spacings", dimension));
  }
  if (const Field* f = Find(h, {"axis mins", "axismins"})) {
    ARISO_ASSIGN_OR_RETURN(layout.origin, ParseAxisDoubles(*f, "axis mins", dimension));
  }
  int space_dimension = 0;
  if (const Field* f = Find(h, {"space dimension"})) {
    const auto v = ParseInt(f->value);
    if (!v || *v < 1 || *v > 16) return FieldError(*f, "space dimension", "must be an integer 1 ... 16");
    space_dimension = static_cast<int>(*v);
  } else if (const Field* s = Find(h, {"space"})) {
    space_dimension = absl::StrContains(absl::AsciiStrToLower(s->value), "time") ? 4 : 3;
  }
  if (const Field* f = Find(h, {"space directions"})) {
    auto dirs = ParseVectors(f->value);
    if (!dirs.ok()) return FieldError(*f, "space directions", dirs.status().message());
    if (static_cast<int>(dirs->size()) != dimension) {
      return FieldError(*f, "space directions",
                        absl::StrCat("has ", dirs->size(), " entries but 'dimension' is ", dimension));
    }
    for (int a = 0; a < dimension; ++a) {
      const auto& dir = (*dirs)[a];
      if (!dir) {
        if (a != dimension - 1 || dimension != 4) {
          return FieldError(*f, "space directions",
                            absl::StrCat("is 'none' for axis ", a,
                                         ": only the time axis (the last of 4) may be non-spatial; per-voxel vectors "
                                         "are not supported"));
        }
        continue;
      }
      if (space_dimension == 0) space_dimension = static_cast<int>(dir->size());
      if (static_cast<int>(dir->size()) != space_dimension) {
        return FieldError(*f, "space directions",
                          absl::StrCat("vector of axis ", a, " has ", dir->size(), " components but the space has ",
                                       space_dimension));
      }
      double length2 = 0;
      for (double c : *dir) length2 += c * c;
      layout.spacing[a] = std::sqrt(length2);
    }
  }
  if (const Field* f = Find(h, {"space origin"})) {
    size_t pos = 0;
    auto origin = ParseVector(f->value, pos);
    if (!origin.ok()) return FieldError(*f, "space origin", origin.status().message());
    if (!*origin || (space_dimension != 0 && static_cast<int>((*origin)->size()) != space_dimension)) {
      return FieldError(*f, "space origin", absl::StrCat("must be a vector of ", space_dimension, " components"));
    }
    for (size_t a = 0; a < (*origin)->size() && a < layout.origin.size(); ++a) layout.origin[a] = (**origin)[a];
  }

  if (const Field* f = Find(h, {"line skip", "lineskip"})) {
    const auto v = ParseInt(f->value);
    if (!v || *v < 0) return FieldError(*f, "line skip", "must be an integer >= 0");
    layout.line_skip = *v;
  }
  if (const Field* f = Find(h, {"byte skip", "byteskip"})) {
    const auto v = ParseInt(f->value);
    if (!v || *v < -1) return FieldError(*f, "byte skip", "must be an integer >= -1");
    if (*v == -1 && layout.encoding != Encoding::kRaw) {
      return FieldError(*f, "byte skip", "-1 (samples at the end of the file) needs 'encoding: raw'");
    }
    layout.byte_skip = *v;
  }

  if (const Field* f = Find(h, {"data file", "datafile"})) {
    ARISO_ASSIGN_OR_RETURN(const DataFiles files, ParseDataFiles(h, *f, dimension));
    int64_t expected_files = 1;
    for (int a = files.subdim; a < dimension; ++a) expected_files *= layout.sizes[a];
    if (static_cast<int64_t>(files.names.size()) != expected_files) {
      return FieldError(*f, "data file",
                        absl::StrCat("names ", files.names.size(), " files but sizes ", sizes_field->value, " with ",
                                     files.subdim, " axes per file need ", expected_files));
    }
    const std::filesystem::path folder = std::filesystem::path(header_path).parent_path();
    for (const std::string& name : files.names) layout.data_files.push_back((folder / name).string());
  } else {
    layout.data_offset = h.data_offset;
  }
  return layout;
}

// Positions `file` after `line_skip` lines (from its current position).
absl::Status SkipLines(InputFile& file, int64_t line_skip) {
  std::string line;
  for (int64_t i = 0; i < line_skip; ++i) {
    ARISO_ASSIGN_OR_RETURN(const bool more, file.ReadLine(line, kMaxLineBytes));
    if (!more) {
      return absl::DataLossError(absl::StrCat(file.path(), ": truncated: 'line skip' is ", line_skip,
                                              " but the data have only ", i, " lines"));
    }
  }
  return absl::OkStatus();
}

// Where the samples of one data file begin (after line and byte skips).
absl::StatusOr<int64_t> RawStart(InputFile& file, int64_t base, const Layout& layout, int64_t bytes) {
  ARISO_RETURN_IF_ERROR(file.Seek(base));
  ARISO_RETURN_IF_ERROR(SkipLines(file, layout.line_skip));
  const int64_t position = file.position();
  if (layout.byte_skip > file.size() - position) return TruncatedError(file, bytes, 0);
  const int64_t start = layout.byte_skip == -1 ? file.size() - bytes : position + layout.byte_skip;
  const int64_t available = file.size() - std::max(start, base);
  if (start < base || available < bytes) return TruncatedError(file, bytes, std::max<int64_t>(0, available));
  return start;
}

absl::Status ReadSamples(InputFile& header_file, const Layout& layout, const ReadOptions& options,
                         SampleBuffer& buffer) {
  ReadProgress progress(options.monitor, layout.bytes);
  // Attached samples follow the header in its file; detached ones fill
  // equal slabs, one file each.
  const bool attached = layout.data_files.empty();
  const size_t count = attached ? 1 : layout.data_files.size();
  const int64_t bytes_per_file = layout.bytes / static_cast<int64_t>(count);
  const int64_t base = attached ? layout.data_offset : 0;
  std::optional<InputFile> data_file;
  auto open = [&](size_t i) -> absl::StatusOr<InputFile*> {
    if (attached) return &header_file;
    ARISO_ASSIGN_OR_RETURN(InputFile f, InputFile::Open(layout.data_files[i]));
    data_file.emplace(std::move(f));
    return &*data_file;
  };
  if (layout.encoding == Encoding::kRaw) {
    // Check that every file holds its samples before committing memory.
    std::vector<int64_t> starts;
    for (size_t i = 0; i < count; ++i) {
      ARISO_ASSIGN_OR_RETURN(InputFile * file, open(i));
      ARISO_ASSIGN_OR_RETURN(const int64_t start, RawStart(*file, base, layout, bytes_per_file));
      starts.push_back(start);
    }
    for (size_t i = 0; i < count; ++i) {
      ARISO_ASSIGN_OR_RETURN(InputFile * file, open(i));
      ARISO_RETURN_IF_ERROR(file->Seek(starts[i]));
      ARISO_RETURN_IF_ERROR(io_internal::ReadSampleBytes(*file, bytes_per_file, buffer, progress));
    }
    return absl::OkStatus();
  }
  for (size_t i = 0; i < count; ++i) {
    ARISO_ASSIGN_OR_RETURN(InputFile * file, open(i));
    ARISO_RETURN_IF_ERROR(file->Seek(base));
    ARISO_RETURN_IF_ERROR(SkipLines(*file, layout.line_skip));
    ARISO_RETURN_IF_ERROR(InflateSamples(*file, layout.byte_skip, bytes_per_file, buffer, progress));
  }
  return absl::OkStatus();
}

// A 4D file whose last size is 1 is read as 3D.
void DropUnitTime(Layout& layout) {
  if (layout.sizes.size() == 4 && layout.sizes[3] == 1) {
    layout.sizes.pop_back();
    layout.spacing.pop_back();
    layout.origin.pop_back();
  }
}

std::string NrrdTypeName(ScalarType type) {
  switch (type) {
    case ScalarType::kFloat32: return "float";
    case ScalarType::kFloat64: return "double";
    default: return std::string(ScalarName(type));
  }
}

template <int D>
std::string HeaderFor(const Grid<D>& grid, bool gzip, const std::string& data_file) {
  using io_internal::FormatDouble;
  std::string h = absl::StrCat("NRRD0004\n# Complete NRRD file format specification at:\n",
                               "# http://teem.sourceforge.net/nrrd/format.html\n", "type: ", NrrdTypeName(grid.type()),
                               "\ndimension: ", D, "\nspace dimension: 3\nsizes: ", absl::StrJoin(grid.dims, " "),
                               "\nspace directions:");
  for (int a = 0; a < 3; ++a) {
    std::array<std::string, 3> v = {"0", "0", "0"};
    v[a] = FormatDouble(grid.spacing[a]);
    absl::StrAppend(&h, " (", absl::StrJoin(v, ","), ")");
  }
  absl::StrAppend(&h, D == 4 ? " none" : "", "\nspace origin: (", FormatDouble(grid.origin[0]), ",",
                  FormatDouble(grid.origin[1]), ",", FormatDouble(grid.origin[2]), ")\n");
  if constexpr (D == 4) {
    absl::StrAppend(&h, "spacings: nan nan nan ", FormatDouble(grid.spacing[3]), "\naxis mins: nan nan nan ",
                    FormatDouble(grid.origin[3]), "\nkinds: domain domain domain time\n");
  } else {
    absl::StrAppend(&h, "kinds: domain domain domain\n");
  }
  if (ScalarSize(grid.type()) > 1) absl::StrAppend(&h, "endian: little\n");
  absl::StrAppend(&h, "encoding: ", gzip ? "gzip" : "raw", "\n");
  if (data_file.empty()) {
    absl::StrAppend(&h, "\n");
  } else {
    absl::StrAppend(&h, "data file: ", data_file, "\n");
  }
  return h;
}

absl::Status WriteSamples(const Samples& samples, bool gzip, OutputFile& out) {
  if (!gzip) {
    return io_internal::ForEachLittleEndianChunk(samples, [&](const char* p, size_t n) { return out.Write(p, n); });
  }
  z_stream zs{};
  if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    return absl::ResourceExhaustedError("cannot initialize zlib");
  }
  struct DeflateEnd {
    z_stream* z;
    ~DeflateEnd() { deflateEnd(z); }
  } end{&zs};
  std::vector<unsigned char> output(size_t{256} << 10);
  auto pump = [&](int flush) -> absl::Status {
    int ret = Z_OK;
    do {
      zs.next_out = output.data();
      zs.avail_out = static_cast<uInt>(output.size());
      ret = deflate(&zs, flush);
      if (ret == Z_STREAM_ERROR) return absl::InternalError("zlib deflate failed");
      ARISO_RETURN_IF_ERROR(out.Write(output.data(), output.size() - zs.avail_out));
    } while (zs.avail_out == 0 || (flush == Z_FINISH && ret != Z_STREAM_END));
    return absl::OkStatus();
  };
  ARISO_RETURN_IF_ERROR(io_internal::ForEachLittleEndianChunk(samples, [&](const char* p, size_t n) {
    zs.next_in = reinterpret_cast<unsigned char*>(const_cast<char*>(p));
    zs.avail_in = static_cast<uInt>(n);
    return pump(Z_NO_FLUSH);
  }));
  return pump(Z_FINISH);
}

}  // namespace

absl::StatusOr<Volume> ReadNrrd(const std::string& path, const ReadOptions& options) {
  ARISO_ASSIGN_OR_RETURN(InputFile file, InputFile::Open(path));
  auto text = ReadHeaderText(file);
  if (!text.ok()) return WithPath(path, text.status());
  auto layout = Interpret(*text, path, options.max_bytes);
  if (!layout.ok()) return WithPath(path, layout.status());
  SampleBuffer buffer(layout->type, layout->bytes);
  ARISO_RETURN_IF_ERROR(ReadSamples(file, *layout, options, buffer));
  buffer.FromByteOrder(layout->big_endian);
  DropUnitTime(*layout);
  auto volume = io_internal::MakeVolume(layout->sizes, buffer.Take(), layout->spacing, layout->origin);
  if (!volume.ok()) return WithPath(path, volume.status());
  return volume;
}

namespace io_internal {

absl::StatusOr<std::optional<NrrdRawSamples>> LocateRawNrrdSamples(const std::string& path, int64_t max_bytes) {
  ARISO_ASSIGN_OR_RETURN(InputFile file, InputFile::Open(path));
  auto text = ReadHeaderText(file);
  if (!text.ok()) return WithPath(path, text.status());
  auto layout = Interpret(*text, path, max_bytes);
  if (!layout.ok()) return WithPath(path, layout.status());
  if (layout->encoding != Encoding::kRaw || layout->data_files.size() > 1) return std::optional<NrrdRawSamples>();
  NrrdRawSamples out;
  const bool attached = layout->data_files.empty();
  std::optional<InputFile> data_file;
  if (!attached) {
    ARISO_ASSIGN_OR_RETURN(InputFile f, InputFile::Open(layout->data_files[0]));
    data_file.emplace(std::move(f));
  }
  InputFile& data = attached ? file : *data_file;
  ARISO_ASSIGN_OR_RETURN(out.offset, RawStart(data, attached ? layout->data_offset : 0, *layout, layout->bytes));
  out.data_path = data.path();
  out.bytes = layout->bytes;
  out.type = layout->type;
  out.big_endian = layout->big_endian;
  DropUnitTime(*layout);
  out.dims = std::move(layout->sizes);
  out.spacing = std::move(layout->spacing);
  out.origin = std::move(layout->origin);
  return std::optional<NrrdRawSamples>(std::move(out));
}

}  // namespace io_internal

template <int D>
absl::Status WriteNrrd(const Grid<D>& grid, const std::string& path, bool gzip) {
  const bool detached = absl::EndsWithIgnoreCase(path, ".nhdr");
  const std::string data_path =
      detached ? std::filesystem::path(path).replace_extension(gzip ? ".raw.gz" : ".raw").string() : path;
  const std::string header =
      HeaderFor(grid, gzip, detached ? std::filesystem::path(data_path).filename().string() : "");
  ARISO_ASSIGN_OR_RETURN(OutputFile out, OutputFile::Open(path));
  ARISO_RETURN_IF_ERROR(out.Write(header.data(), header.size()));
  if (detached) {
    ARISO_RETURN_IF_ERROR(out.Close());
    ARISO_ASSIGN_OR_RETURN(out, OutputFile::Open(data_path));
  }
  ARISO_RETURN_IF_ERROR(WriteSamples(grid.samples, gzip, out));
  return out.Close();
}

template absl::Status WriteNrrd<3>(const Grid<3>&, const std::string&, bool);
template absl::Status WriteNrrd<4>(const Grid<4>&, const std::string&, bool);

absl::Status WriteNrrd(const Volume& volume, const std::string& path, bool gzip) {
  return std::visit([&](const auto& grid) { return WriteNrrd(grid, path, gzip); }, volume);
}

}  // namespace ariso

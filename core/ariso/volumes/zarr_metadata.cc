#include "ariso/volumes/zarr_metadata.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/base/status_macros.h"

namespace ariso::zarr_internal {

const char* BytesCodecName(BytesCodec c) {
  switch (c) {
    case BytesCodec::kBlosc: return "blosc";
    case BytesCodec::kZstd: return "zstd";
    case BytesCodec::kGzip: return "gzip";
    case BytesCodec::kCrc32c: return "crc32c";
  }
  return "?";
}

std::string PrefixOf(const std::string& prefix) {
  if (prefix.empty() || prefix.back() == '/') return prefix;
  return prefix + "/";
}

namespace {
using json = nlohmann::json;
using io_internal::Quote;

constexpr int64_t kMaxMetadataBytes = int64_t{16} << 20;
constexpr int kMaxAxes = 16;

// Thrown by the metadata parsers below and caught at their boundary, where
// the array's name is put in front.
struct MetaError {
  std::string message;
};

[[noreturn]] void Throw(std::string message) { throw MetaError{std::move(message)}; }

// Untrusted JSON for messages: compact, ASCII, at most 60 characters.
std::string Shown(const json& v) {
  std::string text = v.dump(-1, ' ', /*ensure_ascii=*/true, json::error_handler_t::replace);
  if (text.size() > 60) text = text.substr(0, 60) + "...";
  return text;
}

const json& Field(const json& obj, const char* key) {
  if (!obj.is_object()) Throw(absl::StrCat("expected a JSON object, got ", Shown(obj)));
  const auto it = obj.find(key);
  if (it == obj.end()) Throw(absl::StrCat("missing \"", key, "\""));
  return *it;
}

std::string StringOf(const json& v, const std::string& what) {
  if (!v.is_string()) Throw(absl::StrCat(what, " must be a string, got ", Shown(v)));
  return v.get<std::string>();
}

std::vector<int64_t> IntsOf(const json& v, const std::string& what) {
  if (!v.is_array()) Throw(absl::StrCat(what, " must be a list of integers, got ", Shown(v)));
  if (v.size() > static_cast<size_t>(kMaxAxes)) Throw(absl::StrCat(what, " has ", v.size(), " entries (too many)"));
  std::vector<int64_t> out;
  for (const json& e : v) {
    if (!e.is_number_integer()) Throw(absl::StrCat(what, " must be a list of integers, got ", Shown(v)));
    out.push_back(e.get<int64_t>());
  }
  return out;
}

std::vector<double> DoublesOf(const json& v, const std::string& what) {
  if (!v.is_array()) Throw(absl::StrCat(what, " must be a list of numbers, got ", Shown(v)));
  std::vector<double> out;
  for (const json& e : v) {
    if (!e.is_number()) Throw(absl::StrCat(what, " must be a list of numbers, got ", Shown(v)));
    out.push_back(e.get<double>());
  }
  return out;
}

json ParseJson(std::string_view text, const std::string& what) {
  json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded())
    Throw(absl::StrCat(what, " is not JSON (starts with ", Quote(absl::string_view(text.data(), text.size())), ")"));
  return j;
}

// ---------------------------------------------------------------- metadata

std::vector<int> Identity(size_t n) {
  std::vector<int> p(n);
  for (size_t i = 0; i < n; ++i) p[i] = static_cast<int>(i);
  return p;
}

ScalarType ParseV2Dtype(const json& v, bool* big_endian) {
  if (!v.is_string()) Throw(absl::StrCat("dtype ", Shown(v), " is not supported (structured dtypes are not)"));
  const std::string s = v.get<std::string>();
  static const std::pair<const char*, ScalarType> kTypes[] = {
      {"u1", ScalarType::kUint8},   {"i1", ScalarType::kInt8},   {"u2", ScalarType::kUint16},
      {"i2", ScalarType::kInt16},   {"u4", ScalarType::kUint32}, {"i4", ScalarType::kInt32},
      {"f4", ScalarType::kFloat32}, {"f8", ScalarType::kFloat64}};
  if (s.size() == 3 && (s[0] == '<' || s[0] == '>' || s[0] == '|')) {
    for (const auto& [code, type] : kTypes) {
      if (s.compare(1, 2, code) != 0) continue;
      if (s[0] == '|' && ScalarSize(type) > 1) break;
      *big_endian = s[0] == '>';
      return type;
    }
  }
  Throw(absl::StrCat("dtype ", Quote(s),
                     " is not supported (supported: |u1 |i1 <u2 >u2 <i2 >i2 <u4 >u4 <i4 >i4 <f4 >f4 <f8 >f8)"));
}

ScalarType ParseV3DataType(const json& v) {
  static const std::pair<const char*, ScalarType> kTypes[] = {
      {"uint8", ScalarType::kUint8},     {"int8", ScalarType::kInt8},      {"uint16", ScalarType::kUint16},
      {"int16", ScalarType::kInt16},     {"uint32", ScalarType::kUint32},  {"int32", ScalarType::kInt32},
      {"float32", ScalarType::kFloat32}, {"float64", ScalarType::kFloat64}};
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    for (const auto& [name, type] : kTypes) {
      if (s == name) return type;
    }
  }
  Throw(absl::StrCat("data_type ", Shown(v),
                     " is not supported (supported: uint8 int8 uint16 int16 uint32 int32 float32 float64)"));
}

std::array<char, 8> ParseFill(const json& v, ScalarType type) {
  std::array<char, 8> out{};
  if (v.is_null()) return out;
  const bool is_float = type == ScalarType::kFloat32 || type == ScalarType::kFloat64;
  const auto put = [&](auto value) { std::memcpy(out.data(), &value, sizeof(value)); };
  if (v.is_string()) {
    const std::string s = v.get<std::string>();
    if (is_float) {
      const double inf = std::numeric_limits<double>::infinity();
      double d = 0;
      if (s == "NaN") {
        d = std::numeric_limits<double>::quiet_NaN();
      } else if (s == "Infinity") {
        d = inf;
      } else if (s == "-Infinity") {
        d = -inf;
      } else if (s.size() > 2 && s.size() <= 2 + 2 * ScalarSize(type) && s.compare(0, 2, "0x") == 0) {
        uint64_t bits = 0;
        for (size_t i = 2; i < s.size(); ++i) {
          const char c = s[i];
          const int digit = c >= '0' && c <= '9'   ? c - '0'
                            : c >= 'a' && c <= 'f' ? c - 'a' + 10
                            : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                                   : -1;
          if (digit < 0) Throw(absl::StrCat("fill_value ", Quote(s), " is not a hex bit pattern"));
          bits = bits << 4 | static_cast<uint64_t>(digit);
        }
        if (type == ScalarType::kFloat32) {
          put(static_cast<uint32_t>(bits));
        } else {
          put(bits);
        }
        return out;
      } else {
        Throw(absl::StrCat("fill_value ", Quote(s), " is not a number"));
      }
      if (type == ScalarType::kFloat32) {
        put(static_cast<float>(d));
      } else {
        put(d);
      }
      return out;
    }
    Throw(absl::StrCat("fill_value ", Quote(s), " is not an integer of type ", std::string(ScalarName(type))));
  }
  if (!v.is_number()) Throw(absl::StrCat("fill_value ", Shown(v), " is not a number"));
  io_internal::WithScalarType(type, [&](auto zero) {
    using T = decltype(zero);
    if constexpr (std::is_floating_point_v<T>) {
      put(static_cast<T>(v.get<double>()));
    } else {
      const double d = v.get<double>();
      const bool integral = v.is_number_integer() || std::floor(d) == d;
      if (!integral || d < static_cast<double>(std::numeric_limits<T>::min()) ||
          d > static_cast<double>(std::numeric_limits<T>::max())) {
        Throw(absl::StrCat("fill_value ", Shown(v), " is not a value of type ", std::string(ScalarName(type))));
      }
      put(v.is_number_unsigned()  ? static_cast<T>(v.get<uint64_t>())
          : v.is_number_integer() ? static_cast<T>(v.get<int64_t>())
                                  : static_cast<T>(d));
    }
  });
  return out;
}

struct CodecSpec {
  std::string name;
  json config;
};

CodecSpec SpecOf(const json& c) {
  if (c.is_string()) return {c.get<std::string>(), json::object()};
  CodecSpec spec{StringOf(Field(c, "name"), "a codec's name"), json::object()};
  if (c.contains("configuration")) spec.config = c["configuration"];
  if (!spec.config.is_object()) Throw(absl::StrCat("codec ", Quote(spec.name), ": configuration is not an object"));
  return spec;
}

std::optional<BytesCodec> BytesCodecOf(const std::string& name) {
  if (name == "blosc") return BytesCodec::kBlosc;
  if (name == "zstd") return BytesCodec::kZstd;
  if (name == "gzip") return BytesCodec::kGzip;
  if (name == "crc32c") return BytesCodec::kCrc32c;
  return std::nullopt;
}

// A v3 codec list. `sharding` is null where sharding may not appear (inside
// a shard, in an index).
ChunkCodecs ParseV3Codecs(const json& list, size_t ndim, std::optional<Sharding>* sharding);

Sharding ParseSharding(const json& config, size_t ndim) {
  Sharding s;
  s.inner = IntsOf(Field(config, "chunk_shape"), "sharding_indexed chunk_shape");
  if (s.inner.size() != ndim)
    Throw(absl::StrCat("sharding_indexed chunk_shape has ", s.inner.size(), " axes, the array ", ndim));
  for (int64_t c : s.inner) {
    if (c < 1) Throw(absl::StrCat("sharding_indexed chunk_shape ", absl::StrJoin(s.inner, ","), " has a size < 1"));
  }
  s.codecs = ParseV3Codecs(Field(config, "codecs"), ndim, nullptr);
  const ChunkCodecs index =
      ParseV3Codecs(config.contains("index_codecs")
                        ? config["index_codecs"]
                        : json::parse(R"([{"name":"bytes","configuration":{"endian":"little"}},"crc32c"])"),
                    ndim + 1, nullptr);
  if (index.perm != Identity(ndim + 1)) Throw("sharding_indexed index_codecs with transpose are not supported");
  for (BytesCodec c : index.bytes) {
    if (c != BytesCodec::kCrc32c) {
      Throw(absl::StrCat("sharding_indexed index_codecs with ", BytesCodecName(c),
                         " are not supported (only bytes and crc32c)"));
    }
  }
  s.index_big_endian = index.big_endian;
  s.index_crcs = static_cast<int>(index.bytes.size());
  if (config.contains("index_location")) {
    const std::string where = StringOf(config["index_location"], "sharding_indexed index_location");
    if (where != "end" && where != "start") {
      Throw(absl::StrCat("sharding_indexed index_location ", Quote(where), " is neither \"end\" nor \"start\""));
    }
    s.index_at_end = where == "end";
  }
  return s;
}

ChunkCodecs ParseV3Codecs(const json& list, size_t ndim, std::optional<Sharding>* sharding) {
  if (!list.is_array()) Throw(absl::StrCat("codecs must be a list, got ", Shown(list)));
  ChunkCodecs out;
  out.perm = Identity(ndim);
  bool have_array_to_bytes = false, sharded = false;
  for (const json& c : list) {
    const CodecSpec spec = SpecOf(c);
    if (sharded) Throw(absl::StrCat("codec ", Quote(spec.name), " after sharding_indexed is not supported"));
    if (spec.name == "transpose") {
      if (have_array_to_bytes) Throw("transpose after the bytes codec");
      const json& order = Field(spec.config, "order");
      std::vector<int64_t> p;
      if (order.is_string()) {  // pre-1.0 drafts: "C" or "F"
        const std::string o = order.get<std::string>();
        if (o != "C" && o != "F") Throw(absl::StrCat("transpose order ", Quote(o), " is not a permutation"));
        for (size_t i = 0; i < ndim; ++i) p.push_back(static_cast<int64_t>(o == "C" ? i : ndim - 1 - i));
      } else {
        p = IntsOf(order, "transpose order");
      }
      std::vector<bool> seen(ndim, false);
      if (p.size() != ndim)
        Throw(absl::StrCat("transpose order has ", p.size(), " entries, the array ", ndim, " axes"));
      for (int64_t a : p) {
        if (a < 0 || a >= static_cast<int64_t>(ndim) || seen[a]) {
          Throw(absl::StrCat("transpose order ", absl::StrJoin(p, ","), " is not a permutation"));
        }
        seen[a] = true;
      }
      std::vector<int> perm(ndim);
      for (size_t i = 0; i < ndim; ++i) perm[i] = out.perm[p[i]];
      out.perm = perm;
    } else if (spec.name == "bytes" || spec.name == "endian") {
      if (have_array_to_bytes) Throw("two array-to-bytes codecs (bytes, sharding_indexed)");
      have_array_to_bytes = true;
      if (spec.config.contains("endian")) {
        const std::string e = StringOf(spec.config["endian"], "bytes endian");
        if (e != "little" && e != "big") Throw(absl::StrCat("bytes endian ", Quote(e), " is neither little nor big"));
        out.big_endian = e == "big";
      }
    } else if (spec.name == "sharding_indexed") {
      if (sharding == nullptr) Throw("sharding_indexed inside a shard or an index is not supported");
      if (have_array_to_bytes) Throw("two array-to-bytes codecs (bytes, sharding_indexed)");
      if (out.perm != Identity(ndim)) Throw("transpose before sharding_indexed is not supported");
      have_array_to_bytes = sharded = true;
      *sharding = ParseSharding(spec.config, ndim);
    } else if (const auto kind = BytesCodecOf(spec.name)) {
      if (!have_array_to_bytes) Throw(absl::StrCat("codec ", Quote(spec.name), " before the bytes codec"));
      out.bytes.push_back(*kind);
    } else {
      Throw(absl::StrCat("unknown codec ", Quote(spec.name),
                         " (supported: transpose, bytes, sharding_indexed, blosc, zstd, gzip, crc32c)"));
    }
  }
  if (!have_array_to_bytes) Throw("no array-to-bytes codec (bytes or sharding_indexed) in codecs");
  return out;
}

void CheckShape(const ArrayMeta& m) {
  if (m.shape.empty()) Throw("a zero-dimensional array is not a volume");
  if (m.chunks.size() != m.shape.size()) {
    Throw(absl::StrCat("the chunks (", absl::StrJoin(m.chunks, ","), ") and the shape (", absl::StrJoin(m.shape, ","),
                       ") have different numbers of axes"));
  }
  for (int64_t c : m.chunks) {
    if (c < 1) Throw(absl::StrCat("chunk shape ", absl::StrJoin(m.chunks, ","), " has a size < 1"));
  }
}

ArrayMeta ParseV2Array(const json& j) {
  ArrayMeta m;
  m.format = 2;
  if (!Field(j, "zarr_format").is_number_integer() || j["zarr_format"].get<int64_t>() != 2) {
    Throw(absl::StrCat(".zarray has zarr_format ", Shown(j["zarr_format"]), ", not 2"));
  }
  m.shape = IntsOf(Field(j, "shape"), "shape");
  m.chunks = IntsOf(Field(j, "chunks"), "chunks");
  CheckShape(m);
  m.type = ParseV2Dtype(Field(j, "dtype"), &m.codecs.big_endian);
  m.fill = ParseFill(j.value("fill_value", json()), m.type);
  const std::string order = j.contains("order") ? StringOf(j["order"], "order") : "C";
  if (order != "C" && order != "F") Throw(absl::StrCat("order ", Quote(order), " is neither C nor F"));
  m.codecs.perm = Identity(m.shape.size());
  if (order == "F") std::reverse(m.codecs.perm.begin(), m.codecs.perm.end());
  const json compressor = j.value("compressor", json());
  if (!compressor.is_null()) {
    const std::string id = StringOf(Field(compressor, "id"), "compressor id");
    if (id == "blosc") {
      m.codecs.bytes.push_back(BytesCodec::kBlosc);
    } else if (id == "zstd") {
      m.codecs.bytes.push_back(BytesCodec::kZstd);
    } else if (id == "gzip" || id == "zlib") {
      m.codecs.bytes.push_back(BytesCodec::kGzip);
    } else {
      Throw(absl::StrCat("unknown compressor ", Quote(id), " (supported: null, blosc, zstd, gzip, zlib)"));
    }
  }
  const json filters = j.value("filters", json());
  if (!filters.is_null() && !(filters.is_array() && filters.empty())) {
    Throw(absl::StrCat("filters ", Shown(filters), " are not supported (only null)"));
  }
  if (j.contains("dimension_separator")) {
    const std::string sep = StringOf(j["dimension_separator"], "dimension_separator");
    if (sep != "." && sep != "/")
      Throw(absl::StrCat("dimension_separator ", Quote(sep), " is neither \".\" nor \"/\""));
    m.separator = sep[0];
  }
  return m;
}

ArrayMeta ParseV3Array(const json& j) {
  ArrayMeta m;
  m.format = 3;
  m.shape = IntsOf(Field(j, "shape"), "shape");
  m.type = ParseV3DataType(Field(j, "data_type"));
  const json& grid = Field(j, "chunk_grid");
  const std::string grid_name = StringOf(Field(grid, "name"), "chunk_grid name");
  if (grid_name != "regular") Throw(absl::StrCat("chunk_grid ", Quote(grid_name), " is not supported (only regular)"));
  m.chunks = IntsOf(Field(Field(grid, "configuration"), "chunk_shape"), "chunk_shape");
  CheckShape(m);
  m.fill = ParseFill(Field(j, "fill_value"), m.type);
  m.c_prefix = true;
  m.separator = '/';
  if (j.contains("chunk_key_encoding")) {
    const json& enc = j["chunk_key_encoding"];
    const std::string name = StringOf(Field(enc, "name"), "chunk_key_encoding name");
    if (name == "v2") {
      m.c_prefix = false;
      m.separator = '.';
    } else if (name != "default") {
      Throw(absl::StrCat("chunk_key_encoding ", Quote(name), " is not supported (default, v2)"));
    }
    if (enc.contains("configuration") && enc["configuration"].contains("separator")) {
      const std::string sep = StringOf(enc["configuration"]["separator"], "chunk_key_encoding separator");
      if (sep != "." && sep != "/")
        Throw(absl::StrCat("chunk key separator ", Quote(sep), " is neither \".\" nor \"/\""));
      m.separator = sep[0];
    }
  }
  if (j.contains("storage_transformers") &&
      !(j["storage_transformers"].is_array() && j["storage_transformers"].empty())) {
    Throw("storage_transformers are not supported");
  }
  m.codecs = ParseV3Codecs(Field(j, "codecs"), m.shape.size(), &m.sharding);
  if (m.sharding) {
    for (size_t a = 0; a < m.shape.size(); ++a) {
      if (m.chunks[a] % m.sharding->inner[a] != 0) {
        Throw(absl::StrCat("sharding_indexed chunk_shape ", absl::StrJoin(m.sharding->inner, ","),
                           " does not divide the shard shape ", absl::StrJoin(m.chunks, ",")));
      }
    }
  }
  return m;
}

// ------------------------------------------------------------ hierarchies

absl::StatusOr<std::optional<json>> GetJson(ZarrStore& store, const std::string& key) {
  ARISO_ASSIGN_OR_RETURN(const std::optional<int64_t> size, store.Size(key));
  if (!size) return std::optional<json>();
  if (*size > kMaxMetadataBytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(store.Name(key), ": ", *size, " bytes of metadata, more than the limit of ", kMaxMetadataBytes));
  }
  ARISO_ASSIGN_OR_RETURN(const std::optional<std::string> text, store.Get(key));
  if (!text) return std::optional<json>();
  try {
    return std::optional<json>(ParseJson(*text, "the metadata"));
  } catch (const MetaError& e) {
    return absl::InvalidArgumentError(absl::StrCat(store.Name(key), ": ", e.message));
  }
}

// The array at `prefix` (a v2 .zarray or a v3 zarr.json array), parsed;
// nullopt when there is no array there.
absl::StatusOr<std::optional<ArrayMeta>> ArrayMetaAt(ZarrStore& store, const std::string& prefix) {
  const std::string p = PrefixOf(prefix);
  const std::string name = store.Name(prefix);
  const auto parse = [&](const json& j, bool v3) -> absl::StatusOr<std::optional<ArrayMeta>> {
    try {
      ArrayMeta m = v3 ? ParseV3Array(j) : ParseV2Array(j);
      m.name = name;
      m.prefix = p;
      return std::optional<ArrayMeta>(std::move(m));
    } catch (const MetaError& e) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": ", e.message));
    } catch (const json::exception& e) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": malformed metadata: ", e.what()));
    }
  };
  ARISO_ASSIGN_OR_RETURN(std::optional<json> v3, GetJson(store, p + "zarr.json"));
  if (v3) {
    if (!v3->is_object() || v3->value("node_type", json()) != "array") return std::optional<ArrayMeta>();
    if (v3->value("zarr_format", json()) != 3) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, ": zarr.json has zarr_format ", Shown(v3->value("zarr_format", json())), ", not 3"));
    }
    return parse(*v3, true);
  }
  ARISO_ASSIGN_OR_RETURN(std::optional<json> v2, GetJson(store, p + ".zarray"));
  if (v2) return parse(*v2, false);
  return std::optional<ArrayMeta>();
}

AxisKind KindOfName(const std::string& name) {
  if (name == "x" || name == "y" || name == "z") return AxisKind::kSpace;
  if (name == "t") return AxisKind::kTime;
  if (name == "c") return AxisKind::kChannel;
  return AxisKind::kOther;
}

void ApplyTransforms(const json& list, AxesInfo* axes, const std::string& where) {
  if (!list.is_array()) Throw(absl::StrCat(where, " coordinateTransformations must be a list"));
  for (const json& t : list) {
    const std::string type = StringOf(Field(t, "type"), "coordinateTransformations type");
    if (type == "identity") continue;
    if (type != "scale" && type != "translation") {
      Throw(absl::StrCat(where, " coordinateTransformation ", Quote(type), " is not supported (scale, translation)"));
    }
    if (!t.contains(type)) Throw(absl::StrCat(where, " ", type, " without values (a \"path\" is not supported)"));
    const std::vector<double> v = DoublesOf(t[type], absl::StrCat(where, " ", type));
    if (v.size() != axes->scale.size()) {
      Throw(absl::StrCat(where, " ", type, " has ", v.size(), " values for ", axes->scale.size(), " axes"));
    }
    for (size_t a = 0; a < v.size(); ++a) {
      if (!std::isfinite(v[a])) Throw(absl::StrCat(where, " ", type, " has a non-finite value"));
      if (type == "scale") {
        if (v[a] <= 0) Throw(absl::StrCat(where, " scale ", v[a], " is not positive"));
        axes->scale[a] *= v[a];
        axes->translation[a] *= v[a];
      } else {
        axes->translation[a] += v[a];
      }
    }
  }
}

// The axes of an array of `shape` whose kinds are `axes` (or unknown) that
// the volume keeps, checked before any chunk is read.
absl::StatusOr<std::vector<size_t>> KeptAxes(const std::string& name, const std::vector<int64_t>& shape,
                                             const AxesInfo& axes) {
  const size_t n = shape.size();
  std::vector<size_t> kept;
  const auto axis_name = [&](size_t a) {
    return axes.names.size() == n ? absl::StrCat("axis '", axes.names[a], "'") : absl::StrCat("axis ", a);
  };
  if (!axes.kinds.empty()) {
    size_t spaces = 0;
    bool after_space = false;
    for (size_t a = 0; a < n; ++a) {
      const AxisKind k = axes.kinds[a];
      if (k == AxisKind::kSpace) {
        ++spaces;
        after_space = true;
        kept.push_back(a);
        continue;
      }
      if (after_space && shape[a] > 1) {
        return absl::InvalidArgumentError(
            absl::StrCat(name, ": ", axis_name(a), " comes after a space axis; ariso reads [t,] [c,] z, y, x"));
      }
      if (k == AxisKind::kChannel && shape[a] > 1) {
        return absl::InvalidArgumentError(absl::StrCat(name, ": channel ", axis_name(a), " has ", shape[a],
                                                       " channels; ariso reads one scalar channel"));
      }
      if (k == AxisKind::kTime && shape[a] > 1) {
        if (!kept.empty()) {
          return absl::InvalidArgumentError(absl::StrCat(name, ": two time axes of size > 1"));
        }
        kept.push_back(a);
        continue;
      }
      if (k == AxisKind::kOther && shape[a] > 1) {
        return absl::InvalidArgumentError(
            absl::StrCat(name, ": ", axis_name(a), " of size ", shape[a], " is neither space nor time"));
      }
    }
    if (spaces != 3) {
      return absl::InvalidArgumentError(
          absl::StrCat(name, ": ", spaces, " space axes; ariso reads volumes of 3 space axes (and time)"));
    }
  } else {
    size_t first = 0;
    while (n - first > 3 && shape[first] == 1) ++first;
    for (size_t a = first; a < n; ++a) kept.push_back(a);
    if (kept.size() != 3 && kept.size() != 4) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": an array of shape ", absl::StrJoin(shape, "x"),
                                                     "; ariso reads 3 axes (z, y, x) or 4 (t, z, y, x)"));
    }
  }
  return kept;
}

// The array of `meta` as a volume: its axes checked.
absl::StatusOr<VolumeArray> Resolved(ArrayMeta meta, AxesInfo axes) {
  ARISO_ASSIGN_OR_RETURN(std::vector<size_t> kept, KeptAxes(meta.name, meta.shape, axes));
  return VolumeArray{std::move(meta), std::move(axes), std::move(kept)};
}

absl::StatusOr<VolumeArray> ReadGroup(ZarrStore& store, const std::string& prefix, const json& attrs,
                                      const ReadOptions& options) {
  const std::string name = store.Name(prefix);
  std::string path;
  AxesInfo axes;
  try {
    const json& root = attrs.is_object() && attrs.contains("ome") ? attrs["ome"] : attrs;
    if (!root.is_object() || !root.contains("multiscales")) {
      return absl::InvalidArgumentError(absl::StrCat(
          name, ": a Zarr group without OME-Zarr multiscales; give the folder of one of its arrays instead"));
    }
    const json& multiscales = root["multiscales"];
    if (!multiscales.is_array() || multiscales.empty()) Throw("multiscales is not a non-empty list");
    const json& ms = multiscales[0];
    const json& datasets = Field(ms, "datasets");
    if (!datasets.is_array() || datasets.empty()) Throw("multiscales[0].datasets is not a non-empty list");
    if (options.zarr_level < 0 || static_cast<size_t>(options.zarr_level) >= datasets.size()) {
      return absl::InvalidArgumentError(absl::StrCat(name, ": level ", options.zarr_level,
                                                     " does not exist; the group has ", datasets.size(),
                                                     " levels (0 to ", datasets.size() - 1, ")"));
    }
    const json& dataset = datasets[options.zarr_level];
    path = StringOf(Field(dataset, "path"), "dataset path");
    if (path.empty() || path.front() == '/' || path.find("..") != std::string::npos) {
      Throw(absl::StrCat("dataset path ", Quote(path), " is not a relative path inside the group"));
    }
    if (ms.contains("axes")) {
      const json& list = ms["axes"];
      if (!list.is_array()) Throw("multiscales[0].axes is not a list");
      for (const json& axis : list) {
        std::string axis_name, type;
        if (axis.is_string()) {  // OME-Zarr 0.3
          axis_name = axis.get<std::string>();
        } else {
          axis_name = StringOf(Field(axis, "name"), "axis name");
          if (axis.contains("type")) type = StringOf(axis["type"], "axis type");
        }
        AxisKind kind = KindOfName(axis_name);
        if (type == "space") kind = AxisKind::kSpace;
        if (type == "time") kind = AxisKind::kTime;
        if (type == "channel") kind = AxisKind::kChannel;
        if (!type.empty() && type != "space" && type != "time" && type != "channel") kind = AxisKind::kOther;
        axes.kinds.push_back(kind);
        axes.names.push_back(axis_name);
      }
    }
    ARISO_ASSIGN_OR_RETURN(std::optional<ArrayMeta> meta, ArrayMetaAt(store, PrefixOf(prefix) + path));
    if (!meta) {
      return absl::NotFoundError(
          absl::StrCat(name, ": level ", options.zarr_level, " names the array ", Quote(path), ", which is not there"));
    }
    const size_t n = meta->shape.size();
    if (axes.kinds.empty()) {  // OME-Zarr 0.1 and 0.2: t, c, z, y, x
      const char* kNames[] = {"t", "c", "z", "y", "x"};
      if (n != 5) Throw(absl::StrCat("no axes, and the array has ", n, " axes, not 5 (t, c, z, y, x)"));
      for (const char* a : kNames) {
        axes.names.emplace_back(a);
        axes.kinds.push_back(KindOfName(a));
      }
    }
    if (axes.kinds.size() != n) Throw(absl::StrCat(axes.kinds.size(), " axes for an array of ", n, " axes"));
    axes.scale.assign(n, 1.0);
    axes.translation.assign(n, 0.0);
    if (dataset.contains("coordinateTransformations")) {
      ApplyTransforms(dataset["coordinateTransformations"], &axes, "dataset");
    }
    if (ms.contains("coordinateTransformations")) {
      ApplyTransforms(ms["coordinateTransformations"], &axes, "multiscale");
    }
    return Resolved(*std::move(meta), std::move(axes));
  } catch (const MetaError& e) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": OME-Zarr metadata: ", e.message));
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": malformed OME-Zarr metadata: ", e.what()));
  }
}
}  // namespace

std::vector<int64_t> VolumeArray::GridDims() const {
  std::vector<int64_t> dims;
  for (size_t i = kept.size(); i-- > 0;) dims.push_back(meta.shape[kept[i]]);
  return dims;
}

std::vector<double> VolumeArray::GridSpacing() const {
  std::vector<double> spacing;
  const size_t n = meta.shape.size();
  for (size_t i = kept.size(); i-- > 0;) spacing.push_back(axes.scale.size() == n ? axes.scale[kept[i]] : 1.0);
  return spacing;
}

std::vector<double> VolumeArray::GridOrigin() const {
  std::vector<double> origin;
  const size_t n = meta.shape.size();
  for (size_t i = kept.size(); i-- > 0;) {
    origin.push_back(axes.translation.size() == n ? axes.translation[kept[i]] : 0.0);
  }
  return origin;
}

absl::StatusOr<VolumeArray> OpenVolumeArray(ZarrStore& store, const std::string& prefix, const ReadOptions& options) {
  const std::string p = PrefixOf(prefix);
  const std::string name = store.Name(prefix);
  ARISO_ASSIGN_OR_RETURN(std::optional<json> v3, GetJson(store, p + "zarr.json"));
  if (v3) {
    const json node = v3->is_object() ? v3->value("node_type", json()) : json();
    if (node == "group") {
      return ReadGroup(store, prefix, v3->value("attributes", json::object()), options);
    }
    if (node != "array") {
      return absl::InvalidArgumentError(
          absl::StrCat(name, ": zarr.json has node_type ", Shown(node), ", neither \"array\" nor \"group\""));
    }
  } else {
    ARISO_ASSIGN_OR_RETURN(std::optional<json> group, GetJson(store, p + ".zgroup"));
    ARISO_ASSIGN_OR_RETURN(const std::optional<int64_t> zarray, store.Size(p + ".zarray"));
    if (group && !zarray) {
      ARISO_ASSIGN_OR_RETURN(std::optional<json> attrs, GetJson(store, p + ".zattrs"));
      return ReadGroup(store, prefix, attrs ? *attrs : json::object(), options);
    }
  }
  ARISO_ASSIGN_OR_RETURN(std::optional<ArrayMeta> meta, ArrayMetaAt(store, prefix));
  if (!meta) return absl::NotFoundError(absl::StrCat(name, ": no Zarr metadata (.zarray, .zgroup or zarr.json)"));
  if (options.zarr_level != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(name, ": level ", options.zarr_level, " asked, but this is a Zarr array, not an OME-Zarr group"));
  }
  return Resolved(*std::move(meta), AxesInfo{});
}

}  // namespace ariso::zarr_internal

#include "ariso/volumes/zarr.h"

#include <blosc.h>
#include <sys/stat.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

using json = nlohmann::json;
using io_internal::Quote;

constexpr int64_t kMaxChunkBytes = int64_t{1} << 30;
// Chunks may exceed ReadOptions::max_bytes up to this (a small array in one
// larger chunk is common).
constexpr int64_t kMinChunkLimitBytes = int64_t{64} << 20;
constexpr int64_t kMaxChunks = int64_t{1} << 26;
constexpr int64_t kMaxShardEntries = int64_t{1} << 20;
constexpr int64_t kMaxMetadataBytes = int64_t{16} << 20;
constexpr int kMaxAxes = 16;
constexpr uint64_t kEmptyEntry = ~uint64_t{0};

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

enum class BytesCodec { kBlosc, kZstd, kGzip, kCrc32c };

const char* BytesCodecName(BytesCodec c) {
  switch (c) {
    case BytesCodec::kBlosc: return "blosc";
    case BytesCodec::kZstd: return "zstd";
    case BytesCodec::kGzip: return "gzip";
    case BytesCodec::kCrc32c: return "crc32c";
  }
  return "?";
}

// How a chunk's array is stored: its axes permuted (stored axis j holds
// array axis perm[j]; the stored bytes are C order over the permuted shape),
// in a byte order, through bytes-to-bytes codecs (in encoding order).
struct ChunkCodecs {
  std::vector<int> perm;
  bool big_endian = false;
  std::vector<BytesCodec> bytes;
};

struct Sharding {
  std::vector<int64_t> inner;  // inner chunk shape
  ChunkCodecs codecs;          // of the inner chunks
  bool index_at_end = true;
  bool index_big_endian = false;
  int index_crcs = 0;
};

struct ArrayMeta {
  std::string name;    // the array's folder, for messages
  std::string prefix;  // key prefix: "" or "a/b/"
  int format = 2;
  std::vector<int64_t> shape, chunks;  // chunks: the shards' shape when sharded
  ScalarType type = ScalarType::kUint8;
  std::array<char, 8> fill{};  // one sample of the fill value, native order
  ChunkCodecs codecs;
  std::optional<Sharding> sharding;
  bool c_prefix = false;  // v3 default chunk keys: "c/0/1/2"
  char separator = '.';
};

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

// ---------------------------------------------------------------- decoding

// Each decoder returns the decoded bytes or a message (no name: the caller
// adds the array and the chunk). `exact` is the decoded size when known, else
// -1 and the output may not exceed `limit`.
// The output of a stream decoder starts small and grows (doubling, up to
// `cap` + 1 bytes, the one extra byte to see an overlong stream) as data
// really arrive: a chunk that lies about its size costs what it decodes to.
size_t FirstOutputSize(size_t in_size, int64_t cap) {
  return static_cast<size_t>(
      std::min<int64_t>(cap + 1, std::max<int64_t>(int64_t{256} << 10, 4 * static_cast<int64_t>(in_size))));
}

size_t GrownOutputSize(size_t size, int64_t cap) {
  return static_cast<size_t>(std::min<int64_t>(cap + 1, 2 * static_cast<int64_t>(size)));
}

absl::StatusOr<std::string> DecodeZstd(std::string_view in, int64_t exact, int64_t limit) {
  const int64_t cap = exact >= 0 ? exact : limit;
  std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> ctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
  if (ctx == nullptr) return absl::ResourceExhaustedError("cannot create a zstd context");
  std::string out(FirstOutputSize(in.size(), cap), '\0');
  ZSTD_inBuffer ib{in.data(), in.size(), 0};
  ZSTD_outBuffer ob{out.data(), out.size(), 0};
  while (true) {
    const size_t ret = ZSTD_decompressStream(ctx.get(), &ob, &ib);
    if (ZSTD_isError(ret)) {
      return absl::InvalidArgumentError(absl::StrCat("corrupt zstd data: ", ZSTD_getErrorName(ret)));
    }
    if (static_cast<int64_t>(ob.pos) > cap) {
      return absl::InvalidArgumentError(absl::StrCat("zstd data decode to more than ", cap, " bytes"));
    }
    if (ob.pos == ob.size) {  // full: grow (cap + 1 is never reached, see above)
      out.resize(GrownOutputSize(out.size(), cap));
      ob.dst = out.data();
      ob.size = out.size();
      continue;
    }
    if (ib.pos == ib.size) {
      if (ret == 0) break;
      return absl::InvalidArgumentError(absl::StrCat("truncated zstd data (", ob.pos, " bytes decoded)"));
    }
  }
  out.resize(ob.pos);
  return out;
}

absl::StatusOr<std::string> DecodeGzip(std::string_view in, int64_t exact, int64_t limit) {
  const int64_t cap = exact >= 0 ? exact : limit;
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) return absl::ResourceExhaustedError("cannot initialize zlib");
  struct End {
    z_stream* z;
    ~End() { inflateEnd(z); }
  } end{&zs};
  std::string out(FirstOutputSize(in.size(), cap), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  zs.avail_in = static_cast<uInt>(in.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  while (true) {
    const int ret = inflate(&zs, Z_NO_FLUSH);
    const int64_t produced = static_cast<int64_t>(out.size()) - zs.avail_out;
    if (produced > cap) {
      return absl::InvalidArgumentError(absl::StrCat("gzip data decode to more than ", cap, " bytes"));
    }
    if (ret == Z_STREAM_END) {
      out.resize(static_cast<size_t>(produced));
      return out;
    }
    if ((ret == Z_OK || ret == Z_BUF_ERROR) && zs.avail_out == 0) {  // full: grow
      out.resize(GrownOutputSize(out.size(), cap));
      zs.next_out = reinterpret_cast<Bytef*>(out.data()) + produced;
      zs.avail_out = static_cast<uInt>(out.size() - static_cast<size_t>(produced));
      continue;
    }
    if (ret == Z_OK) continue;
    if (ret == Z_BUF_ERROR) {
      return absl::InvalidArgumentError(absl::StrCat("truncated gzip data (", produced, " bytes decoded)"));
    }
    if (ret == Z_MEM_ERROR) return absl::ResourceExhaustedError("zlib is out of memory");
    return absl::InvalidArgumentError(
        absl::StrCat("corrupt gzip data: ", zs.msg != nullptr ? zs.msg : "unknown error"));
  }
}

absl::StatusOr<std::string> DecodeBlosc(std::string_view in, int64_t exact, int64_t limit) {
  size_t nbytes = 0;
  if (blosc_cbuffer_validate(in.data(), in.size(), &nbytes) != 0) {
    return absl::InvalidArgumentError(absl::StrCat("corrupt or truncated blosc data (", in.size(), " bytes)"));
  }
  if (exact >= 0 && static_cast<int64_t>(nbytes) != exact) {
    return absl::InvalidArgumentError(absl::StrCat("blosc data hold ", nbytes, " bytes, expected ", exact));
  }
  if (static_cast<int64_t>(nbytes) > limit) {
    return absl::InvalidArgumentError(absl::StrCat("blosc data decode to more than ", limit, " bytes"));
  }
  std::string out(nbytes, '\0');
  const int got = blosc_decompress_ctx(in.data(), out.data(), out.size(), 1);
  if (got < 0 || static_cast<size_t>(got) != nbytes) {
    return absl::InvalidArgumentError(absl::StrCat("corrupt blosc data (decompression returned ", got, ")"));
  }
  return out;
}

absl::StatusOr<std::string> CheckCrc(std::string data) {
  if (data.size() < 4) return absl::InvalidArgumentError("too short for its crc32c checksum");
  const std::string_view body(data.data(), data.size() - 4);
  uint32_t stored = 0;
  for (int i = 3; i >= 0; --i) stored = stored << 8 | static_cast<unsigned char>(data[body.size() + i]);
  const uint32_t computed = Crc32c(body);
  if (stored != computed) {
    return absl::InvalidArgumentError(
        absl::StrCat("crc32c mismatch (stored ", absl::Hex(stored), ", computed ", absl::Hex(computed), "): corrupt"));
  }
  data.resize(body.size());
  return data;
}

// Undoes `codecs` (in encoding order) on `data`; the result must be `decoded`
// bytes.
absl::StatusOr<std::string> DecodeBytes(std::string data, const std::vector<BytesCodec>& codecs, int64_t decoded) {
  std::vector<int64_t> size_in(codecs.size() + 1, -1);
  size_in[0] = decoded;
  for (size_t i = 0; i < codecs.size(); ++i) {
    if (size_in[i] >= 0 && codecs[i] == BytesCodec::kCrc32c) size_in[i + 1] = size_in[i] + 4;
  }
  const int64_t limit = decoded + 4 * static_cast<int64_t>(codecs.size()) + 64;
  for (size_t i = codecs.size(); i-- > 0;) {
    absl::StatusOr<std::string> next;
    switch (codecs[i]) {
      case BytesCodec::kBlosc: next = DecodeBlosc(data, size_in[i], limit); break;
      case BytesCodec::kZstd: next = DecodeZstd(data, size_in[i], limit); break;
      case BytesCodec::kGzip: next = DecodeGzip(data, size_in[i], limit); break;
      case BytesCodec::kCrc32c: next = CheckCrc(std::move(data)); break;
    }
    if (!next.ok()) return next.status();
    data = std::move(next).value();
  }
  if (static_cast<int64_t>(data.size()) != decoded) {
    return absl::InvalidArgumentError(absl::StrCat("decodes to ", data.size(), " bytes, expected ", decoded,
                                                   " (the chunk's shape times the sample size)"));
  }
  return data;
}

// Copies a decoded chunk (C order over the permuted chunk shape, native
// byte order) whose first sample is at `origin` of the array into `dst` (the
// array, C order over `shape`), clipped to the array.
void CopyChunk(const char* src, const std::vector<int64_t>& chunk, const std::vector<int>& perm,
               const std::vector<int64_t>& origin, const std::vector<int64_t>& shape, char* dst, size_t size) {
  const size_t n = shape.size();
  std::vector<int64_t> astride(n), sstride(n), extent(n), dstride(n);
  int64_t step = 1;
  for (size_t k = n; k-- > 0;) {
    astride[k] = step;
    step *= shape[k];
  }
  step = 1;
  for (size_t j = n; j-- > 0;) {
    sstride[j] = step;
    step *= chunk[perm[j]];
  }
  int64_t base = 0;
  for (size_t j = 0; j < n; ++j) {
    const int a = perm[j];
    extent[j] = std::min(chunk[a], shape[a] - origin[a]);
    dstride[j] = astride[a];
    base += origin[a] * astride[a];
  }
  for (size_t j = 0; j < n; ++j) {
    if (extent[j] <= 0) return;
  }
  std::vector<int64_t> idx(n, 0);
  const int64_t inner = extent[n - 1];
  const bool contiguous = dstride[n - 1] == 1;
  while (true) {
    int64_t s = 0, d = base;
    for (size_t j = 0; j + 1 < n; ++j) {
      s += idx[j] * sstride[j];
      d += idx[j] * dstride[j];
    }
    const char* from = src + static_cast<size_t>(s) * size;
    if (contiguous) {
      std::memcpy(dst + static_cast<size_t>(d) * size, from, static_cast<size_t>(inner) * size);
    } else {
      const int64_t ds = dstride[n - 1];
      for (int64_t i = 0; i < inner; ++i)
        std::memcpy(dst + static_cast<size_t>(d + i * ds) * size, from + i * size, size);
    }
    size_t j = n - 1;
    while (j-- > 0) {
      if (++idx[j] < extent[j]) break;
      idx[j] = 0;
    }
    if (j == static_cast<size_t>(-1)) return;
  }
}

// ---------------------------------------------------------------- reading

struct ArrayData {
  std::vector<int64_t> shape;
  Samples samples;
};

std::string KeyOf(const ArrayMeta& m, const std::vector<int64_t>& idx) {
  std::string key = m.prefix;
  if (m.c_prefix) {
    key += 'c';
    for (int64_t i : idx) absl::StrAppend(&key, std::string(1, m.separator), i);
  } else {
    key += absl::StrJoin(idx, std::string(1, m.separator));
  }
  return key;
}

absl::Status ChunkError(const ArrayMeta& m, const std::string& key, const absl::Status& status) {
  const absl::StatusCode code =
      status.code() == absl::StatusCode::kResourceExhausted ? status.code() : absl::StatusCode::kInvalidArgument;
  return absl::Status(code, absl::StrCat(m.name, ": chunk '", key, "': ", status.message()));
}

// Advances `idx` over a grid of `counts` in C order; false after the last.
bool Next(std::vector<int64_t>& idx, const std::vector<int64_t>& counts) {
  for (size_t a = idx.size(); a-- > 0;) {
    if (++idx[a] < counts[a]) return true;
    idx[a] = 0;
  }
  return false;
}

int64_t ElementCount(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t s : shape) n *= s;
  return n;
}

// Number of chunks of `chunk` covering `shape`, or -1 above kMaxChunks.
int64_t ChunkCount(const std::vector<int64_t>& shape, const std::vector<int64_t>& chunk, std::vector<int64_t>* counts) {
  int64_t total = 1;
  counts->clear();
  for (size_t a = 0; a < shape.size(); ++a) {
    const int64_t c = (shape[a] + chunk[a] - 1) / chunk[a];
    counts->push_back(c);
    if (__builtin_mul_overflow(total, c, &total) || total > kMaxChunks) return -1;
  }
  return total;
}

class ArrayReader {
 public:
  ArrayReader(ZarrStore& store, const ArrayMeta& meta, const ReadOptions& options)
      : store_(store), m_(meta), options_(options), size_(ScalarSize(meta.type)) {}

  absl::StatusOr<ArrayData> Read() {
    const auto bytes = io_internal::CheckedSampleBytes(m_.shape, m_.type, options_.max_bytes);
    if (!bytes.ok()) return io_internal::WithPath(m_.name, bytes.status());
    // The chunks that are decoded whole: the inner chunks of a sharded array.
    const std::vector<int64_t>& decoded = m_.sharding ? m_.sharding->inner : m_.chunks;
    const int64_t chunk_limit = std::min(kMaxChunkBytes, std::max(options_.max_bytes, kMinChunkLimitBytes));
    int64_t chunk_bytes = static_cast<int64_t>(size_);
    for (int64_t c : decoded) {
      if (__builtin_mul_overflow(chunk_bytes, c, &chunk_bytes) || chunk_bytes > chunk_limit) {
        return absl::InvalidArgumentError(absl::StrCat(m_.name, ": chunks of ", absl::StrJoin(decoded, "x"),
                                                       " samples are larger than the limit of ", chunk_limit,
                                                       " bytes a chunk"));
      }
    }
    std::vector<int64_t> counts;
    const int64_t nchunks = ChunkCount(m_.shape, m_.chunks, &counts);
    if (nchunks < 0) {
      return absl::InvalidArgumentError(absl::StrCat(m_.name, ": shape ", absl::StrJoin(m_.shape, "x"),
                                                     " in chunks of ", absl::StrJoin(m_.chunks, "x"),
                                                     " makes more than ", kMaxChunks, " chunks"));
    }
    int64_t total_reads = nchunks;
    std::vector<int64_t> inner_counts;
    if (m_.sharding) {
      std::vector<int64_t> per_shard;
      const int64_t entries = ChunkCount(m_.chunks, m_.sharding->inner, &per_shard);
      if (entries < 0 || entries > kMaxShardEntries) {
        return absl::InvalidArgumentError(absl::StrCat(m_.name, ": shards of ", absl::StrJoin(m_.chunks, "x"),
                                                       " in inner chunks of ", absl::StrJoin(m_.sharding->inner, "x"),
                                                       " have more than ", kMaxShardEntries, " index entries"));
      }
      total_reads = ChunkCount(m_.shape, m_.sharding->inner, &inner_counts);
      if (total_reads < 0) {
        return absl::InvalidArgumentError(absl::StrCat(m_.name, ": shape ", absl::StrJoin(m_.shape, "x"),
                                                       " in inner chunks of ", absl::StrJoin(m_.sharding->inner, "x"),
                                                       " makes more than ", kMaxChunks, " chunks"));
      }
    }

    ArrayData out{m_.shape, {}};
    const int64_t count = ElementCount(m_.shape);
    io_internal::WithScalarType(m_.type, [&](auto zero) {
      using T = decltype(zero);
      T fill{};
      std::memcpy(&fill, m_.fill.data(), sizeof(T));
      out.samples = std::vector<T>(static_cast<size_t>(count), fill);
    });
    dst_ = std::visit([](auto& v) { return reinterpret_cast<char*>(v.data()); }, out.samples);
    progress_.emplace(options_.monitor, total_reads);
    ARISO_RETURN_IF_ERROR(progress_->Update(0));

    std::vector<int64_t> idx(m_.shape.size(), 0);
    do {
      std::vector<int64_t> origin(idx.size());
      for (size_t a = 0; a < idx.size(); ++a) origin[a] = idx[a] * m_.chunks[a];
      const std::string key = KeyOf(m_, idx);
      if (m_.sharding) {
        ARISO_RETURN_IF_ERROR(ReadShard(key, origin));
      } else {
        ARISO_RETURN_IF_ERROR(ReadChunk(key, origin));
      }
    } while (Next(idx, counts));
    return out;
  }

 private:
  absl::Status Advance() { return progress_->Update(++done_); }

  int64_t MaxStored(int64_t decoded) const { return 2 * decoded + (int64_t{1} << 20); }

  // Decodes `stored` (the bytes of one chunk of shape `chunk`) and copies it
  // into the array at `origin`.
  absl::Status Place(const std::string& key, std::string stored, const std::vector<int64_t>& chunk,
                     const ChunkCodecs& codecs, const std::vector<int64_t>& origin) {
    const int64_t decoded = ElementCount(chunk) * static_cast<int64_t>(size_);
    auto data = DecodeBytes(std::move(stored), codecs.bytes, decoded);
    if (!data.ok()) return ChunkError(m_, key, data.status());
    if (codecs.big_endian != (std::endian::native == std::endian::big)) {
      io_internal::SwapBytes(data->data(), static_cast<size_t>(ElementCount(chunk)), size_);
    }
    CopyChunk(data->data(), chunk, codecs.perm, origin, m_.shape, dst_, size_);
    return absl::OkStatus();
  }

  absl::Status ReadChunk(const std::string& key, const std::vector<int64_t>& origin) {
    const int64_t decoded = ElementCount(m_.chunks) * static_cast<int64_t>(size_);
    ARISO_ASSIGN_OR_RETURN(const std::optional<int64_t> stored_size, store_.Size(key));
    if (stored_size) {
      if (*stored_size > MaxStored(decoded)) {
        return ChunkError(
            m_, key,
            absl::InvalidArgumentError(absl::StrCat("holds ", *stored_size, " bytes, more than a chunk of ", decoded,
                                                    " decoded bytes can need")));
      }
      ARISO_ASSIGN_OR_RETURN(std::optional<std::string> stored, store_.Get(key));
      if (stored) ARISO_RETURN_IF_ERROR(Place(key, std::move(*stored), m_.chunks, m_.codecs, origin));
    }
    return Advance();
  }

  absl::Status ReadShard(const std::string& key, const std::vector<int64_t>& shard_origin) {
    const Sharding& s = *m_.sharding;
    std::vector<int64_t> per_shard;
    const int64_t entries = ChunkCount(m_.chunks, s.inner, &per_shard);
    // The inner chunks of this shard that lie in the array (the progress
    // counts those).
    int64_t in_array = 1;
    for (size_t a = 0; a < m_.shape.size(); ++a) {
      const int64_t left = std::max<int64_t>(0, m_.shape[a] - shard_origin[a]);
      in_array *= std::min(per_shard[a], (left + s.inner[a] - 1) / s.inner[a]);
    }
    ARISO_ASSIGN_OR_RETURN(const std::optional<int64_t> shard_size, store_.Size(key));
    if (!shard_size) {
      done_ += in_array;
      return progress_->Update(done_);
    }
    const int64_t index_bytes = 16 * entries + 4 * s.index_crcs;
    if (*shard_size < index_bytes) {
      return ChunkError(
          m_, key,
          absl::InvalidArgumentError(absl::StrCat("shard of ", *shard_size, " bytes is shorter than its index (",
                                                  index_bytes, " bytes): truncated")));
    }
    const int64_t index_at = s.index_at_end ? *shard_size - index_bytes : 0;
    ARISO_ASSIGN_OR_RETURN(std::optional<std::string> index, store_.Get(key, index_at, index_bytes));
    if (!index || static_cast<int64_t>(index->size()) != index_bytes) {
      return ChunkError(m_, key, absl::InvalidArgumentError("shard index truncated"));
    }
    std::string table = std::move(*index);
    for (int i = 0; i < s.index_crcs; ++i) {
      auto checked = CheckCrc(std::move(table));
      if (!checked.ok()) {
        return ChunkError(m_, key,
                          absl::InvalidArgumentError(absl::StrCat("shard index: ", checked.status().message())));
      }
      table = std::move(checked).value();
    }
    if (s.index_big_endian != (std::endian::native == std::endian::big))
      io_internal::SwapBytes(table.data(), 2 * entries, 8);
    const int64_t inner_decoded = ElementCount(s.inner) * static_cast<int64_t>(size_);
    std::vector<int64_t> idx(per_shard.size(), 0);
    int64_t e = 0;
    do {
      std::vector<int64_t> origin(idx.size());
      bool inside = true;
      for (size_t a = 0; a < idx.size(); ++a) {
        origin[a] = shard_origin[a] + idx[a] * s.inner[a];
        inside = inside && origin[a] < m_.shape[a];
      }
      uint64_t offset = 0, nbytes = 0;
      std::memcpy(&offset, table.data() + 16 * e, 8);
      std::memcpy(&nbytes, table.data() + 16 * e + 8, 8);
      ++e;
      if (!inside) continue;
      const std::string inner_key = absl::StrCat(key, "' inner chunk '", absl::StrJoin(idx, ","));
      if (offset == kEmptyEntry && nbytes == kEmptyEntry) {
        ARISO_RETURN_IF_ERROR(Advance());
        continue;
      }
      if (offset > static_cast<uint64_t>(*shard_size) || nbytes > static_cast<uint64_t>(*shard_size) - offset) {
        return ChunkError(m_, inner_key,
                          absl::InvalidArgumentError(absl::StrCat("index entry (offset ", offset, ", ", nbytes,
                                                                  " bytes) lies beyond the shard's ", *shard_size,
                                                                  " bytes: truncated or corrupt shard")));
      }
      if (static_cast<int64_t>(nbytes) > MaxStored(inner_decoded)) {
        return ChunkError(m_, inner_key,
                          absl::InvalidArgumentError(absl::StrCat("holds ", nbytes, " bytes, more than a chunk of ",
                                                                  inner_decoded, " decoded bytes can need")));
      }
      ARISO_ASSIGN_OR_RETURN(std::optional<std::string> stored,
                             store_.Get(key, static_cast<int64_t>(offset), static_cast<int64_t>(nbytes)));
      if (!stored || stored->size() != nbytes) {
        return ChunkError(m_, inner_key, absl::InvalidArgumentError("truncated shard"));
      }
      ARISO_RETURN_IF_ERROR(Place(inner_key, std::move(*stored), s.inner, s.codecs, origin));
      ARISO_RETURN_IF_ERROR(Advance());
    } while (Next(idx, per_shard));
    return absl::OkStatus();
  }

  ZarrStore& store_;
  const ArrayMeta& m_;
  const ReadOptions& options_;
  size_t size_;
  char* dst_ = nullptr;
  std::optional<io_internal::ReadProgress> progress_;
  int64_t done_ = 0;
};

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

std::string PrefixOf(const std::string& prefix) {
  if (prefix.empty() || prefix.back() == '/') return prefix;
  return prefix + "/";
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

enum class AxisKind { kSpace, kTime, kChannel, kOther };

struct AxesInfo {
  std::vector<AxisKind> kinds;  // empty: not known (a plain array)
  std::vector<std::string> names;
  std::vector<double> scale, translation;
};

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

// The volume of the axes `kept` of an array read whole.
absl::StatusOr<Volume> ToVolume(const std::string& name, ArrayData data, const AxesInfo& axes,
                                const std::vector<size_t>& kept) {
  const std::vector<int64_t>& shape = data.shape;
  const size_t n = shape.size();
  std::vector<int64_t> dims;
  std::vector<double> spacing, origin;
  for (size_t i = kept.size(); i-- > 0;) {
    dims.push_back(shape[kept[i]]);
    spacing.push_back(axes.scale.size() == n ? axes.scale[kept[i]] : 1.0);
    origin.push_back(axes.translation.size() == n ? axes.translation[kept[i]] : 0.0);
  }
  auto volume = io_internal::MakeVolume(dims, std::move(data.samples), spacing, origin);
  if (!volume.ok()) return io_internal::WithPath(name, volume.status());
  return volume;
}

// The array of `meta` as a volume: axes checked, then the chunks read.
absl::StatusOr<Volume> ReadArrayVolume(ZarrStore& store, const ArrayMeta& meta, const AxesInfo& axes,
                                       const ReadOptions& options) {
  ARISO_ASSIGN_OR_RETURN(const std::vector<size_t> kept, KeptAxes(meta.name, meta.shape, axes));
  ArrayReader reader(store, meta, options);
  ARISO_ASSIGN_OR_RETURN(ArrayData data, reader.Read());
  return ToVolume(meta.name, std::move(data), axes, kept);
}

absl::StatusOr<Volume> ReadGroup(ZarrStore& store, const std::string& prefix, const json& attrs,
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
    return ReadArrayVolume(store, *meta, axes, options);
  } catch (const MetaError& e) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": OME-Zarr metadata: ", e.message));
  } catch (const json::exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": malformed OME-Zarr metadata: ", e.what()));
  }
}

// ---------------------------------------------------------------- writing

absl::Status MakeFolder(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) return absl::PermissionDeniedError(absl::StrCat(path, ": cannot create the folder: ", ec.message()));
  return absl::OkStatus();
}

absl::StatusOr<std::string> Compress(std::string_view raw, const std::string& codec, const std::string& where) {
  if (codec == "zstd") {
    std::string out(ZSTD_compressBound(raw.size()), '\0');
    const size_t n = ZSTD_compress(out.data(), out.size(), raw.data(), raw.size(), 3);
    if (ZSTD_isError(n)) return absl::InternalError(absl::StrCat(where, ": zstd: ", ZSTD_getErrorName(n)));
    out.resize(n);
    return out;
  }
  z_stream zs{};
  if (deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    return absl::ResourceExhaustedError("cannot initialize zlib");
  }
  std::string out(deflateBound(&zs, static_cast<uLong>(raw.size())), '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(raw.data()));
  zs.avail_in = static_cast<uInt>(raw.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int ret = deflate(&zs, Z_FINISH);
  const size_t n = out.size() - zs.avail_out;
  deflateEnd(&zs);
  if (ret != Z_STREAM_END) return absl::InternalError(absl::StrCat(where, ": deflate failed"));
  out.resize(n);
  return out;
}

template <int D>
absl::Status WriteZarrGrid(const Grid<D>& grid, const std::string& path, const ZarrWriteOptions& options) {
  if (options.chunk < 1 || options.chunks_per_shard < 1 || options.chunk > 1024 || options.chunks_per_shard > 64) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": chunk ", options.chunk, " and chunks per shard ",
                                                   options.chunks_per_shard, " must be in 1..1024 and 1..64"));
  }
  if (options.codec != "zstd" && options.codec != "gzip") {
    return absl::InvalidArgumentError(absl::StrCat(path, ": codec ", Quote(options.codec), " is not zstd or gzip"));
  }
  std::error_code ec;
  if (std::filesystem::exists(path, ec) &&
      (!std::filesystem::is_directory(path, ec) || !std::filesystem::is_empty(path, ec))) {
    return absl::AlreadyExistsError(absl::StrCat(path, ": exists; a Zarr store is written to a new folder"));
  }
  const size_t n = D;
  std::vector<int64_t> shape(n), inner(n), shard(n);
  std::vector<double> scale(n), translation(n);
  json axes = json::array();
  for (size_t a = 0; a < n; ++a) {
    const size_t g = n - 1 - a;  // grid axis of array axis a
    shape[a] = grid.dims[g];
    scale[a] = grid.spacing[g];
    translation[a] = grid.origin[g];
    const bool time = D == 4 && a == 0;
    inner[a] = time ? 1 : options.chunk;
    shard[a] = time ? 1 : options.chunk * options.chunks_per_shard;
    static const char* kNames[] = {"x", "y", "z", "t"};
    axes.push_back({{"name", kNames[g]}, {"type", time ? "time" : "space"}});
  }
  json group = {{"zarr_format", 3},
                {"node_type", "group"},
                {"attributes",
                 {{"ome",
                   {{"version", "0.5"},
                    {"multiscales",
                     {{{"name", "ariso"},
                       {"axes", axes},
                       {"datasets",
                        {{{"path", "0"},
                          {"coordinateTransformations",
                           {{{"type", "scale"}, {"scale", scale}},
                            {{"type", "translation"}, {"translation", translation}}}}}}}}}}}}}}};
  json inner_codecs = {{{"name", "bytes"}, {"configuration", {{"endian", "little"}}}}};
  if (options.codec == "zstd") {
    inner_codecs.push_back({{"name", "zstd"}, {"configuration", {{"level", 3}, {"checksum", false}}}});
  } else {
    inner_codecs.push_back({{"name", "gzip"}, {"configuration", {{"level", 6}}}});
  }
  json dimension_names = json::array();
  for (const json& axis : axes) dimension_names.push_back(axis["name"]);
  json array = {
      {"zarr_format", 3},
      {"node_type", "array"},
      {"shape", shape},
      {"data_type", std::string(ScalarName(grid.type()))},
      {"chunk_grid", {{"name", "regular"}, {"configuration", {{"chunk_shape", shard}}}}},
      {"chunk_key_encoding", {{"name", "default"}, {"configuration", {{"separator", "/"}}}}},
      {"fill_value", 0},
      {"codecs",
       {{{"name", "sharding_indexed"},
         {"configuration",
          {{"chunk_shape", inner},
           {"codecs", inner_codecs},
           {"index_codecs", {{{"name", "bytes"}, {"configuration", {{"endian", "little"}}}}, {{"name", "crc32c"}}}},
           {"index_location", "end"}}}}}},
      {"dimension_names", dimension_names},
      {"attributes", json::object()}};
  ARISO_RETURN_IF_ERROR(MakeFolder(path + "/0"));
  {
    ARISO_ASSIGN_OR_RETURN(io_internal::OutputFile f, io_internal::OutputFile::Open(path + "/zarr.json"));
    const std::string text = group.dump(2) + "\n";
    ARISO_RETURN_IF_ERROR(f.Write(text.data(), text.size()));
    ARISO_RETURN_IF_ERROR(f.Close());
  }
  {
    ARISO_ASSIGN_OR_RETURN(io_internal::OutputFile f, io_internal::OutputFile::Open(path + "/0/zarr.json"));
    const std::string text = array.dump(2) + "\n";
    ARISO_RETURN_IF_ERROR(f.Write(text.data(), text.size()));
    ARISO_RETURN_IF_ERROR(f.Close());
  }
  const size_t size = ScalarSize(grid.type());
  const char* src = grid.Visit([](const auto& v) { return reinterpret_cast<const char*>(v.data()); });
  std::vector<int64_t> shard_counts, per_shard, inner_counts;
  const int64_t entries = ChunkCount(shard, inner, &per_shard);
  if (ChunkCount(shape, shard, &shard_counts) < 0 || entries < 0) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": more than ", kMaxChunks, " shards"));
  }
  const int64_t inner_count = ElementCount(inner);
  std::string raw(static_cast<size_t>(inner_count) * size, '\0');
  std::vector<int64_t> sidx(n, 0);
  do {
    std::string body;
    std::vector<uint64_t> index(2 * static_cast<size_t>(entries), kEmptyEntry);
    std::vector<int64_t> iidx(n, 0);
    int64_t e = 0;
    do {
      std::vector<int64_t> origin(n), extent(n);
      bool inside = true;
      for (size_t a = 0; a < n; ++a) {
        origin[a] = sidx[a] * shard[a] + iidx[a] * inner[a];
        extent[a] = std::min(inner[a], shape[a] - origin[a]);
        inside = inside && extent[a] > 0;
      }
      const int64_t entry = e++;
      if (!inside) continue;
      // Gather the inner chunk (C order over `inner`, zero padded).
      std::fill(raw.begin(), raw.end(), '\0');
      std::vector<int64_t> row(n, 0);
      bool any = false;
      while (true) {
        int64_t s = 0, d = 0;
        for (size_t a = 0; a < n; ++a) {
          s = s * shape[a] + origin[a] + row[a];
          d = d * inner[a] + row[a];
        }
        const size_t bytes = static_cast<size_t>(extent[n - 1]) * size;
        std::memcpy(raw.data() + static_cast<size_t>(d) * size, src + static_cast<size_t>(s) * size, bytes);
        for (size_t b = 0; b < bytes && !any; ++b) any = raw[static_cast<size_t>(d) * size + b] != '\0';
        size_t a = n - 1;
        while (a-- > 0) {
          if (++row[a] < extent[a]) break;
          row[a] = 0;
        }
        if (a == static_cast<size_t>(-1)) break;
      }
      if (!any) continue;  // all fill: an empty entry
      if constexpr (std::endian::native == std::endian::big)
        io_internal::SwapBytes(raw.data(), static_cast<size_t>(inner_count), size);
      ARISO_ASSIGN_OR_RETURN(const std::string packed, Compress(raw, options.codec, path));
      index[2 * entry] = body.size();
      index[2 * entry + 1] = packed.size();
      body += packed;
    } while (Next(iidx, per_shard));
    if (!body.empty()) {
      std::string table(index.size() * 8, '\0');
      std::memcpy(table.data(), index.data(), table.size());
      if constexpr (std::endian::native == std::endian::big) io_internal::SwapBytes(table.data(), index.size(), 8);
      const uint32_t crc = Crc32c(table);
      for (int i = 0; i < 4; ++i) table.push_back(static_cast<char>(crc >> (8 * i)));
      body += table;
      std::string key = path + "/0/c";
      for (size_t a = 0; a + 1 < n; ++a) absl::StrAppend(&key, "/", sidx[a]);
      ARISO_RETURN_IF_ERROR(MakeFolder(key));
      absl::StrAppend(&key, "/", sidx[n - 1]);
      ARISO_ASSIGN_OR_RETURN(io_internal::OutputFile f, io_internal::OutputFile::Open(key));
      ARISO_RETURN_IF_ERROR(f.Write(body.data(), body.size()));
      ARISO_RETURN_IF_ERROR(f.Close());
    }
  } while (Next(sidx, shard_counts));
  return absl::OkStatus();
}

}  // namespace

uint32_t Crc32c(std::string_view bytes) {
  static const std::array<uint32_t, 256> kTable = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) != 0 ? 0x82F63B78u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (const char ch : bytes) c = kTable[(c ^ static_cast<unsigned char>(ch)) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::string LocalZarrStore::Name(std::string_view key) const {
  std::string k(key);
  while (!k.empty() && k.back() == '/') k.pop_back();
  if (k.empty()) return root_;
  return absl::StrCat(root_, "/", k);
}

absl::StatusOr<std::optional<int64_t>> LocalZarrStore::Size(std::string_view key) {
  const std::string path = Name(key);
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) return std::optional<int64_t>();
    return io_internal::ErrnoStatus(path, "stat", errno);
  }
  if (!S_ISREG(st.st_mode)) return absl::InvalidArgumentError(absl::StrCat(path, ": is not a regular file"));
  return std::optional<int64_t>(static_cast<int64_t>(st.st_size));
}

absl::StatusOr<std::optional<std::string>> LocalZarrStore::Get(std::string_view key, int64_t offset, int64_t length) {
  const std::string path = Name(key);
  auto file = io_internal::InputFile::Open(path);
  if (!file.ok()) {
    if (absl::IsNotFound(file.status())) return std::optional<std::string>();
    return file.status();
  }
  const int64_t size = file->size();
  const int64_t begin = std::min(std::max<int64_t>(0, offset), size);
  const int64_t n = length < 0 ? size - begin : std::min(length, size - begin);
  std::string out(static_cast<size_t>(n), '\0');
  ARISO_RETURN_IF_ERROR(file->Seek(begin));
  ARISO_ASSIGN_OR_RETURN(const int64_t got, file->Read(out.data(), n));
  out.resize(static_cast<size_t>(got));
  return std::optional<std::string>(std::move(out));
}

bool IsZarrFolder(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_directory(path, ec)) return false;
  for (const char* name : {".zarray", ".zgroup", "zarr.json"}) {
    if (std::filesystem::is_regular_file(std::filesystem::path(path) / name, ec)) return true;
  }
  return false;
}

absl::StatusOr<Volume> ReadZarr(ZarrStore& store, const std::string& prefix, const ReadOptions& options) {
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
  return ReadArrayVolume(store, *meta, AxesInfo{}, options);
}

absl::StatusOr<Volume> ReadZarr(const std::string& path, const ReadOptions& options) {
  std::string root = path;
  while (root.size() > 1 && root.back() == '/') root.pop_back();
  LocalZarrStore store(root);
  return ReadZarr(store, "", options);
}

template <int D>
absl::Status WriteZarr(const Grid<D>& grid, const std::string& path, const ZarrWriteOptions& options) {
  return WriteZarrGrid(grid, path, options);
}
template absl::Status WriteZarr<3>(const Grid<3>&, const std::string&, const ZarrWriteOptions&);
template absl::Status WriteZarr<4>(const Grid<4>&, const std::string&, const ZarrWriteOptions&);

absl::Status WriteZarr(const Volume& volume, const std::string& path, const ZarrWriteOptions& options) {
  return std::visit([&](const auto& grid) { return WriteZarrGrid(grid, path, options); }, volume);
}

}  // namespace ariso

#include "ariso/volumes/zarr_codecs.h"

#include <blosc.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <memory>
#include <string_view>

#include "absl/strings/str_cat.h"
#include "ariso/volumes/zarr.h"

namespace ariso {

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

namespace zarr_internal {
namespace {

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

}  // namespace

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

}  // namespace zarr_internal
}  // namespace ariso

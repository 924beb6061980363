#include "ariso/volumes/zarr_region.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ariso/base/status_macros.h"
#include "ariso/volumes/io_common.h"
#include "ariso/volumes/zarr_codecs.h"

namespace ariso::zarr_internal {
namespace {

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

// The largest stored chunk a chunk of `decoded` bytes may have.
int64_t MaxStored(int64_t decoded) { return 2 * decoded + (int64_t{1} << 20); }

// Chunks of `chunk` (tiling from `base`) that overlap [begin, end) on one
// axis: the first one's index (from `base`) and how many.
std::pair<int64_t, int64_t> Overlapped(int64_t base, int64_t chunk, int64_t begin, int64_t end) {
  const int64_t first = (begin - base) / chunk;
  return {first, (end - 1 - base) / chunk - first + 1};
}

// Copies the part of a decoded chunk (C order over the permuted chunk shape,
// native byte order) whose first sample is at `origin` of the array that
// lies in the box [lo, hi) into `dst` (the box, C order over hi - lo).
void CopyChunk(const char* src, const std::vector<int64_t>& chunk, const std::vector<int>& perm,
               const std::vector<int64_t>& origin, const std::vector<int64_t>& lo, const std::vector<int64_t>& hi,
               char* dst, size_t size) {
  const size_t n = lo.size();
  std::vector<int64_t> bstride(n), begin(n), end(n), sstride(n), extent(n), dstride(n);
  int64_t step = 1;
  for (size_t k = n; k-- > 0;) {
    bstride[k] = step;
    step *= hi[k] - lo[k];
  }
  step = 1;
  for (size_t j = n; j-- > 0;) {
    sstride[j] = step;
    step *= chunk[perm[j]];
  }
  int64_t sbase = 0, dbase = 0;
  for (size_t a = 0; a < n; ++a) {
    begin[a] = std::max(origin[a], lo[a]);
    end[a] = std::min(origin[a] + chunk[a], hi[a]);
    if (end[a] <= begin[a]) return;
    dbase += (begin[a] - lo[a]) * bstride[a];
  }
  for (size_t j = 0; j < n; ++j) {
    const int a = perm[j];
    extent[j] = end[a] - begin[a];
    dstride[j] = bstride[a];
    sbase += (begin[a] - origin[a]) * sstride[j];
  }
  std::vector<int64_t> idx(n, 0);
  const int64_t inner = extent[n - 1];
  const bool contiguous = dstride[n - 1] == 1;
  while (true) {
    int64_t s = sbase, d = dbase;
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

// One ReadArrayBox call: the box, its samples and the progress so far.
class BoxRead {
 public:
  BoxRead(ZarrStore& store, const ArrayMeta& meta, const std::vector<int64_t>& lo, const std::vector<int64_t>& hi)
      : store_(store), m_(meta), lo_(lo), hi_(hi), size_(ScalarSize(meta.type)) {}

  absl::StatusOr<Samples> Run(const Monitor* monitor) {
    const size_t n = m_.shape.size();
    // The chunks (shards when sharded) the box overlaps, and the chunks
    // decoded whole (inner chunks when sharded) that the progress counts.
    const std::vector<int64_t>& decoded = m_.sharding ? m_.sharding->inner : m_.chunks;
    std::vector<int64_t> first(n), counts(n), box(n);
    int64_t total_reads = 1;
    for (size_t a = 0; a < n; ++a) {
      std::tie(first[a], counts[a]) = Overlapped(0, m_.chunks[a], lo_[a], hi_[a]);
      total_reads *= Overlapped(0, decoded[a], lo_[a], hi_[a]).second;
      box[a] = hi_[a] - lo_[a];
    }
    Samples out;
    const int64_t count = ElementCount(box);
    io_internal::WithScalarType(m_.type, [&](auto zero) {
      using T = decltype(zero);
      T fill{};
      std::memcpy(&fill, m_.fill.data(), sizeof(T));
      out = std::vector<T>(static_cast<size_t>(count), fill);
    });
    dst_ = std::visit([](auto& v) { return reinterpret_cast<char*>(v.data()); }, out);
    progress_.emplace(monitor, total_reads);
    ARISO_RETURN_IF_ERROR(progress_->Update(0));

    std::vector<int64_t> rel(n, 0), idx(n), origin(n);
    do {
      for (size_t a = 0; a < n; ++a) {
        idx[a] = first[a] + rel[a];
        origin[a] = idx[a] * m_.chunks[a];
      }
      const std::string key = KeyOf(m_, idx);
      if (m_.sharding) {
        ARISO_RETURN_IF_ERROR(ReadShard(key, origin));
      } else {
        ARISO_RETURN_IF_ERROR(ReadChunk(key, origin));
      }
    } while (Next(rel, counts));
    return out;
  }

 private:
  absl::Status Advance() { return progress_->Update(++done_); }

  // Decodes `stored` (the bytes of one chunk of shape `chunk`) and copies
  // its part in the box.
  absl::Status Place(const std::string& key, std::string stored, const std::vector<int64_t>& chunk,
                     const ChunkCodecs& codecs, const std::vector<int64_t>& origin) {
    const int64_t decoded = ElementCount(chunk) * static_cast<int64_t>(size_);
    auto data = DecodeBytes(std::move(stored), codecs.bytes, decoded);
    if (!data.ok()) return ChunkError(m_, key, data.status());
    if (codecs.big_endian != (std::endian::native == std::endian::big)) {
      io_internal::SwapBytes(data->data(), static_cast<size_t>(ElementCount(chunk)), size_);
    }
    CopyChunk(data->data(), chunk, codecs.perm, origin, lo_, hi_, dst_, size_);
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
    const size_t n = m_.shape.size();
    std::vector<int64_t> per_shard;
    const int64_t entries = ChunkCount(m_.chunks, s.inner, &per_shard);
    // The inner chunks of this shard that the box overlaps (the progress
    // counts those), and the stride of each axis in the index.
    std::vector<int64_t> first(n), counts(n), stride(n);
    int64_t overlapped = 1, step = 1;
    for (size_t a = n; a-- > 0;) {
      const int64_t begin = std::max(lo_[a], shard_origin[a]);
      const int64_t end = std::min(hi_[a], shard_origin[a] + m_.chunks[a]);
      std::tie(first[a], counts[a]) = Overlapped(shard_origin[a], s.inner[a], begin, end);
      overlapped *= counts[a];
      stride[a] = step;
      step *= per_shard[a];
    }
    ARISO_ASSIGN_OR_RETURN(const std::optional<int64_t> shard_size, store_.Size(key));
    if (!shard_size) {
      done_ += overlapped;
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
    std::vector<int64_t> rel(n, 0), idx(n), origin(n);
    do {
      int64_t e = 0;
      for (size_t a = 0; a < n; ++a) {
        idx[a] = first[a] + rel[a];
        origin[a] = shard_origin[a] + idx[a] * s.inner[a];
        e += idx[a] * stride[a];
      }
      uint64_t offset = 0, nbytes = 0;
      std::memcpy(&offset, table.data() + 16 * e, 8);
      std::memcpy(&nbytes, table.data() + 16 * e + 8, 8);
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
    } while (Next(rel, counts));
    return absl::OkStatus();
  }

  ZarrStore& store_;
  const ArrayMeta& m_;
  const std::vector<int64_t>& lo_;
  const std::vector<int64_t>& hi_;
  size_t size_;
  char* dst_ = nullptr;
  std::optional<io_internal::ReadProgress> progress_;
  int64_t done_ = 0;
};

}  // namespace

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

absl::Status CheckChunkLimits(const ArrayMeta& m, int64_t max_bytes) {
  // The chunks that are decoded whole: the inner chunks of a sharded array.
  const std::vector<int64_t>& decoded = m.sharding ? m.sharding->inner : m.chunks;
  const int64_t chunk_limit = std::min(kMaxChunkBytes, std::max(max_bytes, kMinChunkLimitBytes));
  auto chunk_bytes = static_cast<int64_t>(ScalarSize(m.type));
  for (int64_t c : decoded) {
    if (__builtin_mul_overflow(chunk_bytes, c, &chunk_bytes) || chunk_bytes > chunk_limit) {
      return absl::InvalidArgumentError(absl::StrCat(m.name, ": chunks of ", absl::StrJoin(decoded, "x"),
                                                     " samples are larger than the limit of ", chunk_limit,
                                                     " bytes a chunk"));
    }
  }
  std::vector<int64_t> counts;
  if (ChunkCount(m.shape, m.chunks, &counts) < 0) {
    return absl::InvalidArgumentError(absl::StrCat(m.name, ": shape ", absl::StrJoin(m.shape, "x"), " in chunks of ",
                                                   absl::StrJoin(m.chunks, "x"), " makes more than ", kMaxChunks,
                                                   " chunks"));
  }
  if (m.sharding) {
    std::vector<int64_t> per_shard;
    const int64_t entries = ChunkCount(m.chunks, m.sharding->inner, &per_shard);
    if (entries < 0 || entries > kMaxShardEntries) {
      return absl::InvalidArgumentError(absl::StrCat(m.name, ": shards of ", absl::StrJoin(m.chunks, "x"),
                                                     " in inner chunks of ", absl::StrJoin(m.sharding->inner, "x"),
                                                     " have more than ", kMaxShardEntries, " index entries"));
    }
    if (ChunkCount(m.shape, m.sharding->inner, &counts) < 0) {
      return absl::InvalidArgumentError(absl::StrCat(m.name, ": shape ", absl::StrJoin(m.shape, "x"),
                                                     " in inner chunks of ", absl::StrJoin(m.sharding->inner, "x"),
                                                     " makes more than ", kMaxChunks, " chunks"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<Samples> ReadArrayBox(ZarrStore& store, const ArrayMeta& meta, const std::vector<int64_t>& lo,
                                     const std::vector<int64_t>& hi, const Monitor* monitor) {
  return BoxRead(store, meta, lo, hi).Run(monitor);
}

}  // namespace ariso::zarr_internal

#include "ariso/volumes/dicom_structure.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "ariso/base/status_macros.h"

namespace ariso {
namespace {

constexpr size_t kPreamble = 128, kMetaStart = 132;
constexpr uint32_t kUndefined = 0xffffffff;
constexpr int kMaxDepth = 16;

constexpr uint32_t Tag(uint16_t group, uint16_t element) { return (uint32_t{group} << 16) | element; }
constexpr uint32_t kItem = Tag(0xfffe, 0xe000), kItemEnd = Tag(0xfffe, 0xe00d), kSequenceEnd = Tag(0xfffe, 0xe0dd);
constexpr uint32_t kGroupLength = Tag(0x0002, 0x0000), kTransferSyntax = Tag(0x0002, 0x0010),
                   kPixelData = Tag(0x7fe0, 0x0010);

std::string TagName(uint32_t tag) { return absl::StrFormat("(%04X,%04X)", tag >> 16, tag & 0xffff); }

// The VRs of DICOM PS3.5 that GDCM 3.0 knows, and which of them take a
// 4-byte length in explicit VR (PS3.5 7.1.2).
struct VrInfo {
  bool known = false;
  bool long_length = false;
};
VrInfo Vr(absl::string_view vr) {
  constexpr absl::string_view kShort = "AEASATCSDADSDTFLFDISLOLTPNSHSLSSSTTMUIULUS", kLong = "OBODOFOLOWSQUCUNURUT";
  const auto in = [vr](absl::string_view list) {
    for (size_t i = 0; i < list.size(); i += 2) {
      if (list.substr(i, 2) == vr) return true;
    }
    return false;
  };
  if (in(kLong)) return {true, true};
  return {in(kShort), false};
}

// The syntax the elements are written in.
struct Syntax {
  bool explicit_vr = true;
  bool big_endian = false;
  bool encapsulated = false;  // the pixel data are compressed fragments
};

// The image pixel module's values that GDCM builds the pixel format from.
struct PixelModule {
  std::optional<uint16_t> samples, rows, columns, bits_allocated, bits_stored, high_bit, representation;
  std::string photometric, frames;
  std::optional<uint32_t> pixel_data_bytes;  // native pixel data
  bool encapsulated = false;
};

class Walker {
 public:
  explicit Walker(absl::string_view bytes) : bytes_(bytes) {}

  absl::Status Walk() {
    ARISO_ASSIGN_OR_RETURN(syntax_, MetaGroup());
    const Syntax syntax = syntax_;
    if (pos_ == bytes_.size()) return Error(pos_, "no data set after the file meta group");
    ARISO_RETURN_IF_ERROR(DataSet(syntax, bytes_.size(), /*until_item_end=*/false, 0));
    return CheckPixelModule();
  }

 private:
  uint16_t U16(size_t at, bool big) const {
    const auto b = [&](size_t i) { return static_cast<uint16_t>(static_cast<unsigned char>(bytes_[at + i])); };
    return big ? static_cast<uint16_t>(b(0) << 8 | b(1)) : static_cast<uint16_t>(b(1) << 8 | b(0));
  }
  uint32_t U32(size_t at, bool big) const {
    return big ? uint32_t{U16(at, true)} << 16 | U16(at + 2, true)
               : uint32_t{U16(at + 2, false)} << 16 | U16(at, false);
  }
  uint32_t TagAt(size_t at, bool big) const { return uint32_t{U16(at, big)} << 16 | U16(at + 2, big); }

  absl::Status Error(size_t at, absl::string_view what) const {
    return absl::InvalidArgumentError(absl::StrCat("malformed DICOM at byte ", at, ": ", what));
  }

  // An element's header at pos_: its tag, VR (explicit syntaxes) and
  // length, with pos_ moved to its value.
  struct Header {
    uint32_t tag = 0;
    char vr[2] = {0, 0};
    uint32_t length = 0;
    size_t at = 0;
  };
  absl::StatusOr<Header> ReadHeader(const Syntax& s, size_t end) {
    Header h;
    h.at = pos_;
    if (end - pos_ < 8) return Error(pos_, "an element header cut off");
    h.tag = TagAt(pos_, s.big_endian);
    // Items and delimiters (and byte-swapped ones) have no VR in any syntax.
    if (!s.explicit_vr || h.tag >> 16 == 0xfffe || h.tag >> 16 == 0xfeff) {
      h.length = U32(pos_ + 4, s.big_endian);
      pos_ += 8;
      return h;
    }
    h.vr[0] = bytes_[pos_ + 4];
    h.vr[1] = bytes_[pos_ + 5];
    const VrInfo vr = Vr(absl::string_view(h.vr, 2));
    if (!vr.known) {
      return Error(pos_, absl::StrCat("element ", TagName(h.tag), " has no valid VR"));
    }
    if (vr.long_length) {
      if (end - pos_ < 12) return Error(pos_, "an element header cut off");
      h.length = U32(pos_ + 8, s.big_endian);
      pos_ += 12;
    } else {
      h.length = U16(pos_ + 6, s.big_endian);
      pos_ += 8;
    }
    return h;
  }

  // A defined length must be even and fit before `end`.
  absl::Status CheckLength(const Header& h, size_t end) const {
    if (h.length % 2 != 0) {
      return Error(h.at, absl::StrCat("element ", TagName(h.tag), " has the odd length ", h.length));
    }
    if (h.length > end - pos_) {
      return Error(h.at, absl::StrCat("element ", TagName(h.tag), " claims ", h.length, " bytes, ", end - pos_,
                                      end == bytes_.size() ? " remain in the file (truncated or damaged)"
                                                           : " remain in its sequence or item"));
    }
    return absl::OkStatus();
  }

  absl::StatusOr<Syntax> MetaGroup() {
    if (!IsDicomPart10(bytes_)) return Error(kPreamble, "no \"DICM\" after the 128-byte preamble");
    pos_ = kMetaStart;
    const Syntax meta{.explicit_vr = true, .big_endian = false};
    std::optional<size_t> group_end;
    std::string syntax;
    uint32_t previous = 0;
    bool first = true;
    while (bytes_.size() - pos_ >= 4 && U16(pos_, false) == 0x0002) {
      ARISO_ASSIGN_OR_RETURN(const Header h, ReadHeader(meta, bytes_.size()));
      if (!first && h.tag <= previous) return Error(h.at, absl::StrCat(TagName(h.tag), " out of order"));
      first = false;
      previous = h.tag;
      if (h.length == kUndefined) return Error(h.at, "an undefined length in the file meta group");
      ARISO_RETURN_IF_ERROR(CheckLength(h, bytes_.size()));
      const absl::string_view value = bytes_.substr(pos_, h.length);
      if (h.tag == kGroupLength) {
        if (h.length != 4 || absl::string_view(h.vr, 2) != "UL") return Error(h.at, "a malformed group length");
        group_end = pos_ + 4 + U32(pos_, false);
      } else if (h.tag == kTransferSyntax) {
        syntax = std::string(absl::StripTrailingAsciiWhitespace(absl::StripSuffix(value, absl::string_view("\0", 1))));
      }
      pos_ += h.length;
    }
    if (group_end && *group_end != pos_) {
      return Error(
          pos_, absl::StrCat("the file meta group ends here, not at byte ", *group_end, " as its group length says"));
    }
    if (syntax.empty()) return Error(pos_, "no Transfer Syntax UID (0002,0010) in the file meta group");
    if (syntax.size() > 64 || syntax.find_first_not_of("0123456789.") != std::string::npos) {
      return Error(pos_, "the Transfer Syntax UID is not a UID");
    }
    if (syntax == "1.2.840.10008.1.2") return Syntax{.explicit_vr = false};
    if (syntax == "1.2.840.10008.1.2.1") return Syntax{};
    if (syntax == "1.2.840.10008.1.2.2") return Syntax{.big_endian = true};
    for (absl::string_view encapsulated : {"1.2.840.10008.1.2.4.50", "1.2.840.10008.1.2.4.51", "1.2.840.10008.1.2.4.57",
                                           "1.2.840.10008.1.2.4.70", "1.2.840.10008.1.2.4.80", "1.2.840.10008.1.2.4.81",
                                           "1.2.840.10008.1.2.4.90", "1.2.840.10008.1.2.4.91", "1.2.840.10008.1.2.5"}) {
      if (syntax == encapsulated) return Syntax{.encapsulated = true};
    }
    return absl::InvalidArgumentError(
        absl::StrCat("transfer syntax ", syntax,
                     " is not one ariso reads (uncompressed, RLE, JPEG, JPEG-LS, JPEG 2000; not deflated or video)"));
  }

  // Elements from pos_ to `end`, or to an item delimiter when
  // `until_item_end` (then `end` bounds the search).
  absl::Status DataSet(const Syntax& s, size_t end, bool until_item_end, int depth) {
    bool first = true;
    uint32_t previous = 0;
    while (true) {
      if (pos_ == end) {
        if (until_item_end) return Error(pos_, "an item without its delimiter");
        return absl::OkStatus();
      }
      ARISO_ASSIGN_OR_RETURN(const Header h, ReadHeader(s, end));
      if (h.tag >> 16 == 0xfffe || h.tag >> 16 == 0xfeff) {
        if (h.tag == kItemEnd && until_item_end) {
          if (h.length != 0) return Error(h.at, "an item delimiter with a length");
          return absl::OkStatus();
        }
        return Error(h.at, absl::StrCat("the item tag ", TagName(h.tag), " outside a sequence"));
      }
      if (!first && h.tag <= previous) return Error(h.at, absl::StrCat(TagName(h.tag), " out of order"));
      first = false;
      previous = h.tag;
      ARISO_RETURN_IF_ERROR(Value(s, h, end, depth));
    }
  }

  absl::Status Value(const Syntax& s, const Header& h, size_t end, int depth) {
    const absl::string_view vr(h.vr, 2);
    if (h.length == kUndefined) {
      if (h.tag == kPixelData) {
        if (depth == 0 && !s.encapsulated) return Error(h.at, "compressed pixel data in an uncompressed syntax");
        if (vr != "OB" && vr != "OW") return Error(h.at, "compressed pixel data that are not OB or OW");
        if (depth == 0) pixel_.encapsulated = true;
        return Fragments(s, end);
      }
      if (s.explicit_vr && vr == "UN") return Sequence(Syntax{.explicit_vr = false}, h, end, depth);
      if (!s.explicit_vr || vr == "SQ") return Sequence(s, h, end, depth);
      return Error(h.at, absl::StrCat("element ", TagName(h.tag), " (", vr, ") has an undefined length"));
    }
    ARISO_RETURN_IF_ERROR(CheckLength(h, end));
    const size_t value_end = pos_ + h.length;
    const bool opens_with_item = h.length >= 8 && TagAt(pos_, s.big_endian) == kItem;
    if (vr == "SQ") return Sequence(s, h, value_end, depth);
    if ((!s.explicit_vr || vr == "UN") && opens_with_item && h.tag != kPixelData) {
      return Sequence(Syntax{.explicit_vr = false}, h, value_end, depth);
    }
    if (depth == 0) Record(s, h);
    pos_ = value_end;
    return absl::OkStatus();
  }

  // The items of a sequence: up to `end` (a defined length; then pos_ must
  // land on it) or up to its delimiter.
  absl::Status Sequence(const Syntax& s, const Header& h, size_t end, int depth) {
    if (depth + 1 > kMaxDepth) return Error(h.at, absl::StrCat("sequences nested deeper than ", kMaxDepth));
    const bool defined = h.length != kUndefined;
    while (true) {
      if (defined && pos_ == end) return absl::OkStatus();
      ARISO_ASSIGN_OR_RETURN(const Header item, ReadHeader(s, end));
      if (item.tag == kSequenceEnd && !defined) {
        if (item.length != 0) return Error(item.at, "a sequence delimiter with a length");
        return absl::OkStatus();
      }
      if (item.tag != kItem) {
        return Error(item.at, absl::StrCat(TagName(item.tag), " where sequence ", TagName(h.tag), " needs an item"));
      }
      if (item.length == kUndefined) {
        ARISO_RETURN_IF_ERROR(DataSet(s, end, /*until_item_end=*/true, depth + 1));
      } else {
        ARISO_RETURN_IF_ERROR(CheckLength(item, end));
        ARISO_RETURN_IF_ERROR(DataSet(s, pos_ + item.length, /*until_item_end=*/false, depth + 1));
      }
    }
  }

  // Encapsulated pixel data: items of defined length, then the delimiter.
  absl::Status Fragments(const Syntax& s, size_t end) {
    for (int items = 0;; ++items) {
      ARISO_ASSIGN_OR_RETURN(const Header item, ReadHeader(s, end));
      if (item.tag == kSequenceEnd) {
        if (item.length != 0) return Error(item.at, "a sequence delimiter with a length");
        // The basic offset table, then at least one fragment.
        if (items < 2) return Error(item.at, "compressed pixel data without a fragment");
        return absl::OkStatus();
      }
      if (item.tag != kItem || item.length == kUndefined) {
        return Error(item.at, "encapsulated pixel data holds something other than fragments of defined length");
      }
      ARISO_RETURN_IF_ERROR(CheckLength(item, end));
      pos_ += item.length;
    }
  }

  // The image pixel module's values, from the top data set.
  void Record(const Syntax& s, const Header& h) {
    const auto us = [&](std::optional<uint16_t>& out) {
      if (h.length == 2)
        out = U16(pos_, s.big_endian);
      else
        out = 0;  // not a US: refused below
    };
    const auto text = [&](std::string& out) {
      out = std::string(absl::StripAsciiWhitespace(
          absl::StripSuffix(bytes_.substr(pos_, std::min<size_t>(h.length, 64)), absl::string_view("\0", 1))));
    };
    switch (h.tag) {
      case Tag(0x0028, 0x0002): us(pixel_.samples); break;
      case Tag(0x0028, 0x0004): text(pixel_.photometric); break;
      case Tag(0x0028, 0x0008): text(pixel_.frames); break;
      case Tag(0x0028, 0x0010): us(pixel_.rows); break;
      case Tag(0x0028, 0x0011): us(pixel_.columns); break;
      case Tag(0x0028, 0x0100): us(pixel_.bits_allocated); break;
      case Tag(0x0028, 0x0101): us(pixel_.bits_stored); break;
      case Tag(0x0028, 0x0102): us(pixel_.high_bit); break;
      case Tag(0x0028, 0x0103): us(pixel_.representation); break;
      case kPixelData: pixel_.pixel_data_bytes = h.length; break;
      default: break;
    }
  }

  absl::Status CheckPixelModule() const {
    const PixelModule& p = pixel_;
    const auto bad = [](absl::string_view what) {
      return absl::InvalidArgumentError(absl::StrCat("not an image ariso reads: ", what));
    };
    if (!p.pixel_data_bytes && !p.encapsulated) return bad("no Pixel Data (7FE0,0010)");
    if (p.encapsulated != syntax_.encapsulated) return bad("uncompressed pixel data in a compressed syntax");
    if (!p.rows || !p.columns || *p.rows == 0 || *p.columns == 0) return bad("Rows and Columns must be at least 1");
    if (p.samples.value_or(1) != 1) {
      return bad(absl::StrCat(*p.samples, " samples per pixel (color); ariso reads grayscale series"));
    }
    if (!p.bits_allocated || (*p.bits_allocated != 8 && *p.bits_allocated != 16 && *p.bits_allocated != 32)) {
      return bad(absl::StrCat(p.bits_allocated.value_or(0), " bits allocated per sample; ariso reads 8, 16 and 32"));
    }
    const uint16_t stored = p.bits_stored.value_or(*p.bits_allocated);
    if (stored == 0 || stored > *p.bits_allocated || p.high_bit.value_or(stored - 1) != stored - 1) {
      return bad(absl::StrCat("Bits Stored ", stored, " and High Bit ", p.high_bit.value_or(stored - 1), " with ",
                              *p.bits_allocated, " bits allocated"));
    }
    if (p.representation.value_or(0) > 1) return bad("a Pixel Representation other than 0 and 1");
    if (p.photometric != "MONOCHROME1" && p.photometric != "MONOCHROME2") {
      return bad(absl::StrCat("Photometric Interpretation \"", p.photometric,
                              "\"; ariso reads MONOCHROME1 and MONOCHROME2 series"));
    }
    if (!p.frames.empty() && p.frames != "1") return bad("a multi-frame image; ariso reads series of slices");
    if (p.encapsulated && *p.bits_allocated > 16) return bad("compressed samples of more than 16 bits");
    const uint64_t needed = (uint64_t{*p.rows} * *p.columns * (*p.bits_allocated / 8) + 1) / 2 * 2;  // even
    if (p.pixel_data_bytes && *p.pixel_data_bytes != needed) {
      return absl::DataLossError(
          absl::StrCat("its pixel data hold ", *p.pixel_data_bytes, " bytes, not the ", needed, " its header gives"));
    }
    return absl::OkStatus();
  }

  absl::string_view bytes_;
  size_t pos_ = 0;
  Syntax syntax_;
  PixelModule pixel_;
};

}  // namespace

bool IsDicomPart10(absl::string_view head) { return head.size() >= kMetaStart && head.substr(kPreamble, 4) == "DICM"; }

absl::Status CheckDicomStructure(absl::string_view bytes) { return Walker(bytes).Walk(); }

}  // namespace ariso

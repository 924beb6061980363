// ariso's walk of DICOM Part 10 structure (volumes/dicom_structure.h): files
// built element by element here, one rule broken at a time; every
// truncation of a valid file; the slices pydicom and gdcmconv wrote for the
// fuzz corpus in every transfer syntax; and the three files that made GDCM
// abort, refused with an error naming the file.
#include "ariso/volumes/dicom_structure.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <map>

#include "ariso/volumes/file_bytes.h"
#include "ariso/volumes/volume_io.h"
#include "test_util.h"

namespace ariso {
namespace {

std::string U16(uint16_t v) { return std::string{static_cast<char>(v & 0xff), static_cast<char>(v >> 8)}; }
std::string U32(uint32_t v) { return U16(static_cast<uint16_t>(v & 0xffff)) + U16(static_cast<uint16_t>(v >> 16)); }
constexpr uint32_t kUndefined = 0xffffffff;

// An explicit VR little endian element; `length` overrides the value's.
std::string Element(uint16_t group, uint16_t element, const std::string& vr, const std::string& value,
                    std::optional<uint32_t> length = {}) {
  const bool long_form = std::string("OBODOFOLOWSQUCUNURUT").find(vr) % 2 == 0;
  const uint32_t n = length.value_or(static_cast<uint32_t>(value.size()));
  std::string out = U16(group) + U16(element) + vr;
  out += long_form ? U16(0) + U32(n) : U16(static_cast<uint16_t>(n));
  return out + value;
}
std::string Implicit(uint16_t group, uint16_t element, const std::string& value, std::optional<uint32_t> length = {}) {
  return U16(group) + U16(element) + U32(length.value_or(static_cast<uint32_t>(value.size()))) + value;
}
std::string Item(const std::string& content, std::optional<uint32_t> length = {}) {
  return Implicit(0xfffe, 0xe000, content, length);
}
const std::string kItemEnd = Implicit(0xfffe, 0xe00d, ""), kSequenceEnd = Implicit(0xfffe, 0xe0dd, "");
std::string Even(std::string s) { return s.size() % 2 == 0 ? s : s + '\0'; }

// A whole file: preamble, "DICM", the meta group (with its length) and
// `dataset`.
std::string File(const std::string& dataset, const std::string& syntax = "1.2.840.10008.1.2.1", int length_error = 0) {
  const std::string meta =
      Element(0x0002, 0x0001, "OB", std::string("\0\1", 2)) + Element(0x0002, 0x0010, "UI", Even(syntax));
  return std::string(128, '\0') + "DICM" +
         Element(0x0002, 0x0000, "UL", U32(static_cast<uint32_t>(meta.size() + length_error))) + meta + dataset;
}

// A valid 2 x 2 image, element by element (tag -> bytes), to break.
std::map<uint32_t, std::string> Image() {
  std::map<uint32_t, std::string> e;
  const auto us = [&](uint16_t el, uint16_t v) { e[0x00280000u | el] = Element(0x0028, el, "US", U16(v)); };
  e[0x00080060] = Element(0x0008, 0x0060, "CS", "CT");
  us(0x0002, 1);
  e[0x00280004] = Element(0x0028, 0x0004, "CS", "MONOCHROME2 ");
  us(0x0010, 2);
  us(0x0011, 2);
  us(0x0100, 16);
  us(0x0101, 12);
  us(0x0102, 11);
  us(0x0103, 0);
  e[0x7fe00010] = Element(0x7fe0, 0x0010, "OW", std::string(8, '\x07'));
  return e;
}
std::string Join(const std::map<uint32_t, std::string>& elements) {
  std::string out;
  for (const auto& [tag, bytes] : elements) out += bytes;
  return out;
}

// The error of `bytes`, "OK" when they pass.
std::string Walk(const std::string& bytes) {
  const absl::Status s = CheckDicomStructure(bytes);
  return s.ok() ? "OK" : std::string(s.message());
}
#define EXPECT_REFUSED(bytes, needle) EXPECT_NE(Walk(bytes).find(needle), std::string::npos) << Walk(bytes)

TEST(DicomStructure, AValidFilePassesAndEveryTruncationIsRefused) {
  const std::string file = File(Join(Image()));
  EXPECT_EQ(Walk(file), "OK");
  EXPECT_TRUE(IsDicomPart10(file));
  for (size_t n = 0; n < file.size(); ++n) {
    EXPECT_NE(Walk(file.substr(0, n)), "OK") << "cut to " << n << " of " << file.size() << " bytes";
  }
  std::string no_magic = file;
  no_magic[129] = 'X';
  EXPECT_FALSE(IsDicomPart10(no_magic));
  EXPECT_REFUSED(no_magic, "no \"DICM\"");
}

TEST(DicomStructure, TheFileMetaGroupIsChecked) {
  EXPECT_REFUSED(File(Join(Image()), "1.2.840.10008.1.2.1", 2), "as its group length says");
  EXPECT_REFUSED(File(Join(Image()), "1.2.840.10008.1.2.1.99"), "not one ariso reads");
  EXPECT_REFUSED(File(Join(Image()), "1.2.840.10008.1.2.4.100"), "not one ariso reads");
  EXPECT_REFUSED(File(Join(Image()), "1.2.x"), "not a UID");
  EXPECT_REFUSED(File(""), "no data set");
  // A meta element whose length runs past the file.
  std::string file = File(Join(Image()));
  file[132 + 12 + 8 + 3] = '\x7f';  // (0002,0001) OB: the top byte of its 4-byte length
  EXPECT_REFUSED(file, "remain in the file");
}

TEST(DicomStructure, ElementsAreChecked) {
  auto e = Image();
  e[0x00080060] = Element(0x0008, 0x0060, "ZZ", "CT");
  EXPECT_REFUSED(File(Join(e)), "no valid VR");
  e = Image();
  e[0x00080060] = Element(0x0008, 0x0060, "CS", "CTX");
  EXPECT_REFUSED(File(Join(e)), "odd length 3");
  e = Image();
  e[0x00081030] = Element(0x0008, 0x1030, "UT", "", kUndefined);
  EXPECT_REFUSED(File(Join(e)), "(0008,1030) (UT) has an undefined length");
  // Out of order: Modality after the pixel module's first element.
  e = Image();
  std::string bytes = Join(e);
  const std::string modality = e[0x00080060];
  bytes.erase(0, modality.size());
  bytes.insert(e[0x00280002].size(), modality);
  EXPECT_REFUSED(File(bytes), "(0008,0060) out of order");
  EXPECT_REFUSED(File(Item("") + Join(Image())), "(FFFE,E000) outside a sequence");
  EXPECT_REFUSED(File(Implicit(0xfeff, 0x00e0, "") + Join(Image())), "outside a sequence");
}

TEST(DicomStructure, SequencesAndItemsAreChecked) {
  // Nested sequences (0040,0275) of defined length, 16 deep pass, 17 do not.
  const auto nested = [](int depth, bool undefined) {
    std::string inner;
    for (int d = 0; d < depth; ++d) {
      inner = undefined ? Element(0x0040, 0x0275, "SQ", Item(inner, kUndefined) + kItemEnd + kSequenceEnd, kUndefined)
                        : Element(0x0040, 0x0275, "SQ", Item(inner));
    }
    auto e = Image();
    e[0x00400275] = inner;
    return File(Join(e));
  };
  for (const bool undefined : {false, true}) {
    EXPECT_EQ(Walk(nested(16, undefined)), "OK");
    EXPECT_REFUSED(nested(17, undefined), "nested deeper than 16");
  }
  auto e = Image();
  e[0x00400275] = Element(0x0040, 0x0275, "SQ", Item(Element(0x0008, 0x0100, "SH", "T1")), kUndefined);
  EXPECT_REFUSED(File(Join(e)), "needs an item");  // no sequence delimiter: the next element is no item
  e[0x00400275] =
      Element(0x0040, 0x0275, "SQ", Item(Element(0x0008, 0x0100, "SH", "T1"), kUndefined) + kSequenceEnd, kUndefined);
  EXPECT_REFUSED(File(Join(e)), "outside a sequence");  // the item has no delimiter
  e[0x00400275] = Element(0x0040, 0x0275, "SQ", Item(Element(0x0008, 0x0100, "SH", "T1"), 12));
  EXPECT_REFUSED(File(Join(e)), "remain in its sequence or item");
  // Implicit VR: a defined-length value that opens with an item is walked
  // as the sequence GDCM's dictionary makes of it.
  const std::string implicit_image = Implicit(0x0028, 0x0002, U16(1)) + Implicit(0x0028, 0x0004, "MONOCHROME2 ") +
                                     Implicit(0x0028, 0x0010, U16(2)) + Implicit(0x0028, 0x0011, U16(2)) +
                                     Implicit(0x0028, 0x0100, U16(16)) + Implicit(0x7fe0, 0x0010, std::string(8, 0));
  EXPECT_EQ(Walk(File(implicit_image, "1.2.840.10008.1.2")), "OK");
  EXPECT_REFUSED(File(Implicit(0x0008, 0x1140, Item("", kUndefined)) + implicit_image, "1.2.840.10008.1.2"),
                 "without its delimiter");
}

TEST(DicomStructure, TheImageIsOneArisoReads) {
  auto e = Image();
  e[0x7fe00010] = Element(0x7fe0, 0x0010, "OW", std::string(6, 0));
  EXPECT_REFUSED(File(Join(e)), "its pixel data hold 6 bytes, not the 8");
  e = Image();
  e[0x00280002] = Element(0x0028, 0x0002, "US", U16(3));
  EXPECT_REFUSED(File(Join(e)), "3 samples per pixel");
  e = Image();
  e[0x00280100] = Element(0x0028, 0x0100, "US", U16(12));
  EXPECT_REFUSED(File(Join(e)), "12 bits allocated");
  e = Image();
  e[0x00280102] = Element(0x0028, 0x0102, "US", U16(15));
  EXPECT_REFUSED(File(Join(e)), "High Bit 15");
  e = Image();
  e[0x00280010] = Element(0x0028, 0x0010, "US", U16(0));
  EXPECT_REFUSED(File(Join(e)), "Rows and Columns");
  e = Image();
  e[0x00280004] = Element(0x0028, 0x0004, "CS", "PALETTE COLOR ");
  EXPECT_REFUSED(File(Join(e)), "PALETTE COLOR");
  e = Image();
  e[0x00280008] = Element(0x0028, 0x0008, "IS", "4 ");
  EXPECT_REFUSED(File(Join(e)), "multi-frame");
  e = Image();
  e.erase(0x7fe00010);
  EXPECT_REFUSED(File(Join(e)), "no Pixel Data");
  // Compressed pixel data: only in a compressed syntax, with a fragment.
  const std::string fragments = Item("") + Item(std::string(10, '\x01')) + kSequenceEnd;
  e = Image();
  e[0x7fe00010] = Element(0x7fe0, 0x0010, "OB", fragments, kUndefined);
  EXPECT_REFUSED(File(Join(e)), "compressed pixel data in an uncompressed syntax");
  EXPECT_EQ(Walk(File(Join(e), "1.2.840.10008.1.2.5")), "OK");
  EXPECT_REFUSED(File(Join(Image()), "1.2.840.10008.1.2.5"), "uncompressed pixel data in a compressed syntax");
  e[0x7fe00010] = Element(0x7fe0, 0x0010, "OB", Item("") + kSequenceEnd, kUndefined);
  EXPECT_REFUSED(File(Join(e), "1.2.840.10008.1.2.5"), "without a fragment");
}

// The fuzz corpus' pairs of slices (4 bytes give the first's length): the
// seeds, or the inputs whose names start with `prefix`.
std::vector<std::pair<std::string, std::string>> CorpusSlices(const std::string& prefix) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(ARISO_SOURCE_DIR) + "/fuzz/corpus/dicom")) {
    const std::string name = entry.path().filename();
    if (prefix.empty() ? name.starts_with("regression-") : !name.starts_with(prefix)) continue;
    const std::string pair = *ReadFileBytes(entry.path());
    uint32_t first = 0;
    std::memcpy(&first, pair.data(), 4);
    out.emplace_back(name, pair.substr(4, first));
    out.emplace_back(name, pair.substr(4 + first));
  }
  return out;
}

TEST(DicomStructure, SlicesOfEveryTransferSyntaxPass) {
  const auto slices = CorpusSlices("");
  EXPECT_EQ(slices.size(), 12u);  // explicit, implicit, RLE, JPEG, JPEG-LS, JPEG 2000
  for (const auto& [name, bytes] : slices) EXPECT_EQ(Walk(bytes), "OK") << name;
}

// The files that made GDCM assert (and `ariso info`, the server, abort):
// refused first, with an error that names the file.
TEST(DicomStructure, TheFilesThatAbortedGdcmAreRefusedNamingThem) {
  const auto slices = CorpusSlices("regression-gdcm-assert-");
  ASSERT_EQ(slices.size(), 6u);
  for (size_t i = 0; i < slices.size(); i += 2) {
    EXPECT_REFUSED(slices[i].second, "malformed DICOM at byte");
    const std::string folder = testing::TempDir() + "/" + slices[i].first;
    std::filesystem::create_directories(folder);
    testing::WriteFile(folder + "/slice.dcm", slices[i].second);
    const auto read = ReadVolume(folder);
    EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument) << read.status();
    EXPECT_NE(read.status().message().find(folder + "/slice.dcm: malformed DICOM"), std::string::npos) << read.status();
  }
}

// An input the fuzzer found that passes the walk and makes GDCM segfault
// ("Must downscale data from 17 bits to 16"): GDCM's child dies, the read
// is an error naming the slice.
TEST(DicomStructure, ACrashInGdcmIsAnErrorNamingTheSlice) {
  const auto slices = CorpusSlices("regression-gdcm-segfault-");
  ASSERT_EQ(slices.size(), 2u);
  const std::string folder = testing::TempDir() + "/segfault";
  std::filesystem::create_directories(folder);
  testing::WriteFile(folder + "/a.dcm", slices[0].second);
  testing::WriteFile(folder + "/b.dcm", slices[1].second);
  const auto read = ReadVolume(folder);
  EXPECT_EQ(read.status().code(), absl::StatusCode::kInvalidArgument) << read.status();
  EXPECT_NE(
      read.status().message().find("the reader process died of SIGSEGV (a crash) while reading " + folder + "/b.dcm"),
      std::string::npos)
      << read.status();
}

}  // namespace
}  // namespace ariso

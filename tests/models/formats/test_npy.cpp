// The .npy reader on hostile headers: every size read from the file is
// checked before it is used, and every failure is a FormatError naming the
// file (issue: fuzzed readers). Each case was a crash or a silent wrong
// answer before the header parser was rewritten without std::regex.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "models/formats/npz.hpp"

namespace vkm::formats {
namespace {

// A version-1 .npy file: magic, version, little-endian header length, header, data.
std::string npy(const std::string& header, const std::string& data = "") {
  std::string h = header;
  while ((10 + h.size() + 1) % 64) h += ' ';
  h += '\n';
  std::string out = "\x93NUMPY";
  out += char(1), out += char(0);
  if (h.size() > 65535) {  // version 2: a four-byte length
    out[6] = char(2);
    const uint32_t n = uint32_t(h.size());
    out.append(reinterpret_cast<const char*>(&n), 4);
  } else {
    out += char(h.size() & 0xff), out += char(h.size() >> 8);
  }
  return out + h + data;
}

std::string error_of(const std::string& bytes) {
  try {
    parse_npy(bytes, "case.npy");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(Npy, ReadsAValidArrayInBothOrders) {
  float v[6] = {1, 2, 3, 4, 5, 6};
  const std::string data(reinterpret_cast<const char*>(v), sizeof v);
  NpyArray c = parse_npy(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", data), "c.npy");
  ASSERT_EQ(c.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(c.values, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  NpyArray f = parse_npy(npy("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 3), }", data), "f.npy");
  EXPECT_EQ(f.values, (std::vector<double>{1, 3, 5, 2, 4, 6}));
  NpyArray scalar = parse_npy(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (), }", data.substr(0, 4)), "s.npy");
  EXPECT_TRUE(scalar.shape.empty());
  EXPECT_EQ(scalar.values, std::vector<double>{1});
}

TEST(Npy, AnEmptyArrayIsValidAndEmpty) {
  NpyArray a = parse_npy(npy("{'descr': '<f8', 'fortran_order': False, 'shape': (0, 3), }"), "empty.npy");
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{0, 3}));
  EXPECT_TRUE(a.values.empty());
}

TEST(Npy, AShapeWhoseElementCountWrapsIsAnError) {
  // (2^63 + 1) x 2 wraps to 2 elements in 64 bits; the data holds exactly 2.
  const std::string e = error_of(npy("{'descr': '<f4', 'fortran_order': True, 'shape': (9223372036854775809, 2), }",
                                     std::string(8, '\0')));
  EXPECT_NE(e.find("case.npy"), std::string::npos) << e;
  EXPECT_NE(e.find("implausibly large"), std::string::npos) << e;
  EXPECT_NE(error_of(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296), }")).find("implausibly"),
            std::string::npos);
}

TEST(Npy, HugeOrMalformedDescriptionsAreErrors) {
  // A 200 KB 'descr' overflowed std::regex's recursion (SIGSEGV).
  const std::string e = error_of(npy("{'descr': '<" + std::string(200000, 'f') + "', 'fortran_order': False, 'shape': (1,), }"));
  EXPECT_NE(e.find("case.npy"), std::string::npos) << e.substr(0, 200);
  // Digits that std::stoul refused with an exception of its own.
  EXPECT_NE(error_of(npy("{'descr': '<fx', 'fortran_order': False, 'shape': (1,), }")).find("dtype"), std::string::npos);
  EXPECT_NE(error_of(npy("{'descr': '<S99999999999999999999', 'fortran_order': False, 'shape': (1,), }")).find("dtype"),
            std::string::npos);
}

TEST(Npy, MalformedHeadersNameWhatIsWrong) {
  EXPECT_NE(error_of(npy("{'fortran_order': False, 'shape': (1,), }")).find("'descr'"), std::string::npos);
  EXPECT_NE(error_of(npy("{'descr': '<f4', 'shape': (1,), }")).find("'fortran_order'"), std::string::npos);
  EXPECT_NE(error_of(npy("{'descr': '<f4', 'fortran_order': Maybe, 'shape': (1,), }")).find("fortran_order"), std::string::npos);
  EXPECT_NE(error_of(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (1, x), }")).find("whole numbers"),
            std::string::npos);
  EXPECT_NE(error_of(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (-1, 2), }")).find("whole numbers"),
            std::string::npos);
  EXPECT_NE(error_of(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2", "")).find("shape"), std::string::npos);
  EXPECT_NE(error_of(npy("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }", "abc")).find("truncated"),
            std::string::npos);
}

}  // namespace
}  // namespace vkm::formats

namespace vkm::formats {
namespace {

// The fuzzer's find (tests/fuzz, fuzz_npz): a small archive whose entry
// claims gigabytes; reading it allocated them (out of memory).
TEST(Npz, AnEntryLargerThanTheArchiveCanHoldIsAnError) {
  const std::string path = VKMOCAP_SOURCE_DIR "/tests/models/formats/npz_claims_4gb.npz";
  try {
    read_npz(path);
    FAIL() << "accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vkm::formats

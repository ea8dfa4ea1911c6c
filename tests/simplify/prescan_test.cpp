// prescan_test: the prescans of text_prescan.h on files larger than their read blocks (the
// bad-input catalogue's files are all a few hundred bytes): a binary PLY is walked in blocks of
// 1 MiB, so its defects here sit past the first block, across a block's end and in the last
// one; and the words and numbers of text lines (line_tokens.h) split as an istream's >> would.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "common/error.h"
#include "simplify/line_tokens.h"
#include "simplify/mesh_io.h"
#include "simplify/text_prescan.h"

namespace feaprep {
namespace {

namespace fs = std::filesystem;

// A strip of n triangles over a row of n + 2 points, as a binary PLY (little- or big-endian).
// extra_list: each vertex also carries a list property (so no vertex record has a fixed size).
struct PlyStrip {
  int triangles = 200000;  // 1.2 MiB of vertices, 2.6 MiB of faces: both past the first block
  bool big = false;
  bool extra_list = false;
  bool face_flag = false;   // each face starts with a uchar before its list (14-byte records)
  long bad_face = -1;       // this face's index bad_corner is out of range
  int bad_corner = 2;
  std::uintmax_t cut = 0;   // bytes cut off the end
  int trailing = 0;         // bytes appended

  int vertices() const { return triangles + 2; }
  std::string write(const fs::path& path) const {
    std::ostringstream head;
    head << "ply\nformat " << (big ? "binary_big_endian" : "binary_little_endian") << " 1.0\n"
         << "element vertex " << vertices() << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (extra_list) head << "property list uchar short extra\n";
    head << "element face " << triangles << "\n" << (face_flag ? "property uchar flag\n" : "")
         << "property list uchar int vertex_indices\nend_header\n";
    std::string data = head.str();
    auto put = [&](const void* p, int n) {
      const char* c = static_cast<const char*>(p);
      for (int k = 0; k < n; ++k) data.push_back(c[big ? n - 1 - k : k]);
    };
    for (int i = 0; i < vertices(); ++i) {
      const float p[3] = {static_cast<float>(i / 2), static_cast<float>(i % 2), 0.0f};
      for (float x : p) put(&x, 4);
      if (extra_list) {
        const std::uint8_t n = static_cast<std::uint8_t>(i % 3);
        put(&n, 1);
        for (int k = 0; k < n; ++k) {
          const std::int16_t s = static_cast<std::int16_t>(k);
          put(&s, 2);
        }
      }
    }
    for (int t = 0; t < triangles; ++t) {
      const std::uint8_t three = 3, flag = 1;
      if (face_flag) put(&flag, 1);
      put(&three, 1);
      const std::int32_t idx[3] = {t, t % 2 ? t + 2 : t + 1, t % 2 ? t + 1 : t + 2};
      for (int k = 0; k < 3; ++k) {
        const std::int32_t v = (t == bad_face && k == bad_corner) ? vertices() + 7 : idx[k];
        put(&v, 4);
      }
    }
    data.resize(data.size() - cut);
    data.append(static_cast<size_t>(trailing), '\0');
    std::ofstream(path, std::ios::binary).write(data.data(), static_cast<std::streamsize>(data.size()));
    return path.string();
  }
};

class BinaryPly : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("feaprep_prescan_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path file(const char* name) const { return dir_ / name; }
  // The error check_ply_file throws for the strip, or an empty Error when none.
  static Error error_of(const std::string& path) {
    try {
      check_ply_file(path, fs::file_size(path));
    } catch (const Error& e) {
      return e;
    }
    return Error("", "", "", -1, "");
  }
  fs::path dir_;
};

TEST_F(BinaryPly, WellFormedStripsPassAndReadWhole) {
  for (const bool big : {false, true})
    for (const bool extra : {false, true}) {
      PlyStrip s;
      s.big = big;
      s.extra_list = extra;
      const std::string path = s.write(file("strip.ply"));
      const Error e = error_of(path);
      EXPECT_EQ(e.reason(), "") << "big " << big << " extra " << extra << ": " << e.what();
      if (!big && !extra) {  // and OpenMesh reads what the prescan let through
        const TriangleSoup soup = read_soup(path);
        EXPECT_EQ(soup.points.size(), static_cast<size_t>(s.vertices()));
        ASSERT_EQ(soup.faces.size(), static_cast<size_t>(s.triangles));
        EXPECT_EQ(soup.faces.back()[0], s.triangles - 1);
      }
    }
}

TEST_F(BinaryPly, AnIndexOutOfRangeIsNamedWhereverItLies) {
  // faces in the second block, across blocks, and the very last one
  for (const long bad : {100000L, 150000L, 199999L})
    for (const bool extra : {false, true}) {
      PlyStrip s;
      s.bad_face = bad;
      s.extra_list = extra;
      const Error e = error_of(s.write(file("bad_index.ply")));
      EXPECT_EQ(e.stage(), "validate") << e.what();
      EXPECT_EQ(e.element(), "face") << e.what();
      EXPECT_EQ(e.index(), bad) << e.what();
      EXPECT_NE(e.reason().find("vertex index out of range (" + std::to_string(s.vertices() + 7)), std::string::npos)
          << e.what();
    }
}

// An index whose four bytes lie across the end of a read block: the block after it must start
// with the bytes left over. The faces are read in blocks of 1 MiB from the face element's start
// (the vertex records, all of one size, are skipped at once), so with 14-byte records the first
// block ends in face 74898's first index, the second in face 149796's second.
TEST_F(BinaryPly, AnIndexAcrossTwoReadBlocksIsReadWhole) {
  constexpr long kBlock = 1 << 20, kRecord = 14;
  for (const long end : {kBlock, 2 * kBlock}) {
    PlyStrip s;
    s.face_flag = true;
    s.bad_face = end / kRecord;
    const long at = end % kRecord - 2;  // the block's end, in bytes from the first index
    ASSERT_NE(at % 4, 0) << "the block must end inside an index";
    s.bad_corner = static_cast<int>(at / 4);
    const Error e = error_of(s.write(file("across_blocks.ply")));
    EXPECT_EQ(e.index(), s.bad_face) << e.what();
    EXPECT_NE(e.reason().find("vertex index out of range (" + std::to_string(s.vertices() + 7) + ","), std::string::npos)
        << e.what();
  }
}

TEST_F(BinaryPly, TruncationNamesTheRecordItEndsIn) {
  PlyStrip s;
  const std::uintmax_t face_bytes = 13ull * s.triangles;
  // inside face 150000 (5 of its 13 bytes there: the count and one index)
  s.cut = face_bytes - (150000ull * 13 + 5);
  Error e = error_of(s.write(file("cut_faces.ply")));
  EXPECT_EQ(e.stage(), "read") << e.what();
  EXPECT_NE(e.reason().find("truncated: the binary PLY ends inside face 150000 of 200000"), std::string::npos)
      << e.what();
  // inside vertex 100000 (fixed-size records, walked at once): 6 of its 12 bytes left
  s.cut = face_bytes + 12ull * (s.vertices() - 100000) - 6;
  e = error_of(s.write(file("cut_vertices.ply")));
  EXPECT_NE(e.reason().find("truncated: the binary PLY ends inside vertex 100000 of 200002"), std::string::npos)
      << e.what();
  // the same with variable vertex records: vertex 100000's list cut
  s.extra_list = true;
  std::uintmax_t after = face_bytes;  // the bytes from vertex 100000's list count on
  for (int i = 100000; i < s.vertices(); ++i) after += 12 + 1 + 2 * (i % 3);
  s.cut = after - 12;  // its coordinates stay, its list count goes
  e = error_of(s.write(file("cut_lists.ply")));
  EXPECT_NE(e.reason().find("truncated: the binary PLY ends inside vertex 100000 of 200002"), std::string::npos)
      << e.what();
}

TEST_F(BinaryPly, TrailingBytesAreCounted) {
  PlyStrip s;
  s.trailing = 1 << 20;  // a whole block more
  const Error e = error_of(s.write(file("trailing.ply")));
  EXPECT_NE(e.reason().find(std::to_string(1 << 20) + " bytes after the last element"), std::string::npos) << e.what();
}

// The words of a line as an istringstream's >> splits them, and numbers only when whole.
TEST(LineTokens, SplitLikeAStreamAndParseWholeWords) {
  for (const std::string& line : {std::string("v 1.5\t-2e3  +4 "), std::string(" \v\ff 1/2/3\r7//9  -1"),
                                 std::string(""), std::string("   "), std::string("x\0y z", 5)}) {
    std::istringstream ss(line);
    std::vector<std::string> want, got;
    for (std::string t; ss >> t;) want.push_back(t);
    LineTokens words(line);
    for (std::string_view t; words.next(&t);) got.emplace_back(t);
    EXPECT_EQ(got, want) << "line '" << line << "'";
  }
  double x = 0;
  long i = 0;
  const std::string text = "1.5 1.5abc +7 7/8 12345678901234567890123 nan";
  LineTokens words(text);
  std::string_view t;
  ASSERT_TRUE(words.next(&t));
  EXPECT_TRUE(parse_real(t, &x));
  EXPECT_EQ(x, 1.5);
  ASSERT_TRUE(words.next(&t));
  EXPECT_FALSE(parse_real(t, &x));
  ASSERT_TRUE(words.next(&t));
  EXPECT_TRUE(parse_integer(t, &i));
  EXPECT_EQ(i, 7);
  ASSERT_TRUE(words.next(&t));
  EXPECT_FALSE(parse_integer(t, &i));                 // "7/8" is not one integer
  EXPECT_TRUE(parse_integer(t.substr(0, 1), &i));     // its part before the slash is
  EXPECT_EQ(i, 7);
  ASSERT_TRUE(words.next(&t));
  EXPECT_FALSE(parse_integer(t, &i));                 // beyond a long
  ASSERT_TRUE(words.next(&t));
  EXPECT_TRUE(parse_real(t, &x));                     // a number, not finite: the caller says so
  EXPECT_FALSE(parse_integer(std::string_view(), &i));
  EXPECT_FALSE(words.next(&t));
}

}  // namespace
}  // namespace feaprep

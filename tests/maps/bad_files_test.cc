// Bad map files: each gives MapError naming the file and the rule, never a crash or a huge allocation.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <sstream>
#include <ostream>
#include <string>

#include "maps/file_bytes.h"
#include "herd/maps/octomap_file.h"
#include "herd/maps/pgm.h"
#include "herd/maps/world.h"
#include "tests/maps/test_support.h"

namespace herd::maps {
namespace {

const std::string kCorpus = std::string(HERD_CORPUS_DIR) + "/";
const std::string kGeb = std::string(HERD_DATA_DIR) + "/maps/geb079.bt";

struct Bad {
  std::string file;
  std::string message;  // a fragment the error must contain
};

void PrintTo(const Bad& b, std::ostream* os) { *os << b.file; }

class BadFile : public ::testing::TestWithParam<Bad> {};

TEST_P(BadFile, GivesMapErrorNamingFileAndRule) {
  const Bad& b = GetParam();
  try {
    World::load(kCorpus + b.file);
    FAIL() << b.file << " loaded without error";
  } catch (const MapError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(b.file), std::string::npos) << what;
    EXPECT_NE(what.find(b.message), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, BadFile,
    ::testing::Values(Bad{"truncated_pgm.yaml", "truncated pixel data"}, Bad{"garbage_pgm.yaml", "bad magic number"},
                      Bad{"huge_pgm.yaml", "exceeds the limit"}, Bad{"missing_image.yaml", "key 'image': "},
                      Bad{"no_image_key.yaml", "key 'image': missing"},
                      Bad{"no_resolution.yaml", "key 'resolution': missing"},
                      Bad{"resolution_string.yaml", "key 'resolution': must be a number"},
                      Bad{"negative_resolution.yaml", "key 'resolution': must be in [1e-06, 1000] m, got -0.05"},
                      Bad{"zero_resolution.yaml", "key 'resolution': must be in [1e-06, 1000] m, got 0"},
                      Bad{"thresh_above_one.yaml", "key 'occupied_thresh': must be in [0, 1], got 1.65"},
                      Bad{"thresh_negative.yaml", "key 'free_thresh': must be in [0, 1], got -0.1"},
                      Bad{"origin_scalar.yaml", "key 'origin': must be a list"},
                      Bad{"origin_yaw.yaml", "yaw must be 0"}, Bad{"bad_mode.yaml", "key 'mode'"},
                      Bad{"unknown_key.yaml", "key 'free_threshold': unknown"},
                      Bad{"malformed.yaml", "malformed YAML"}, Bad{"not_a_mapping.yaml", "expected a YAML mapping"},
                      Bad{"empty.yaml", "file is empty"}, Bad{"empty.bt", "file is empty"},
                      Bad{"empty.ot", "file is empty"}, Bad{"garbage.bt", "first line must be"},
                      Bad{"wrong_type.ot", "more than the limit"},
                      Bad{"header_only.bt", "truncated"}, Bad{"negative_res.bt", "'res' must be a number in [1e-06, 1000] m"},
                      Bad{"huge_res.bt", "'res' must be a number in [1e-06, 1000] m"},
                      Bad{"huge_resolution.yaml", "key 'resolution': must be in [1e-06, 1000] m, got 1e+200"},
                      Bad{"far_origin.yaml", "key 'origin': x and y must be within +-1e9 m"},
                      Bad{"unknown_key.json", "key 'rectangle': unknown"},
                      Bad{"negative_radius.json", "key 'circles[0].radius': must be > 0, got -1"},
                      Bad{"bad_dimension.json", "key 'dimension': must be 2 or 3"},
                      Bad{"truncated.json", "malformed JSON"}),
    [](const auto& info) {
      std::string n = info.param.file;
      for (char& c : n)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return n;
    });

TEST(BadPgm, ParserRefusesBadValuesAndDimensions) {
  EXPECT_THROW(decode_pgm(test::read_file(kCorpus + "ascii_over_maxval.pgm"), "x.pgm"), MapError);
  EXPECT_THROW(decode_pgm(test::read_file(kCorpus + "zero_maxval.pgm"), "x.pgm"), MapError);
  EXPECT_THROW(decode_pgm("P5\n-3 4\n255\n", "x.pgm"), MapError);
  EXPECT_THROW(decode_pgm("P5\n3", "x.pgm"), MapError);
  EXPECT_THROW(decode_pgm("P2\n2 2\n255\n1 2 3", "x.pgm"), MapError);
  EXPECT_THROW(decode_pgm("P5\n99999999999999999999 1\n255\n", "x.pgm"), MapError);
  try {
    decode_pgm("P5\n1000000 1000000\n255\n", "big.pgm");
    FAIL();
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("big.pgm: PGM image of 1000000 x 1000000 pixels exceeds"), std::string::npos);
  }
}

TEST(BadFiles, DirectoryAndMissingFile) {
  const auto dir = test::temp_dir("dirs");
  std::filesystem::create_directories(dir / "folder.bt");
  std::filesystem::create_directories(dir / "folder.yaml");
  for (const char* name : {"folder.bt", "folder.yaml"}) {
    try {
      World::load((dir / name).string());
      FAIL();
    } catch (const MapError& e) {
      EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(World::load((dir / "absent.bt").string()), MapError);
  EXPECT_THROW(World::load((dir / "map.png").string()), MapError);
}

// geb079 as a full .ot file, written by OctoMap itself.
std::string geb079_as_ot() {
  octomap::OcTree tree(0.1);
  std::istringstream in(test::read_file(kGeb));
  tree.readBinary(in);
  std::ostringstream out;
  tree.write(out);
  return out.str();
}

std::size_t data_offset(const std::string& bytes) { return bytes.find("\ndata\n") + 6; }

TEST(BadOctomap, ValidCopiesLoad) {
  const std::string bt = test::read_file(kGeb);
  const std::string ot = geb079_as_ot();
  const Grid a = decode_octomap(bt, "geb079.bt");
  const Grid b = decode_octomap(ot, "geb079.ot");
  EXPECT_EQ(a.nx, b.nx);
  EXPECT_EQ(a.ny, b.ny);
  EXPECT_EQ(a.nz, b.nz);
  EXPECT_EQ(a.counts().occupied, b.counts().occupied);
  EXPECT_EQ(a.counts().free, b.counts().free);
  // The .bt stream is decoded without OctoMap, the .ot one through OctoMap's tree: the same voxels.
  EXPECT_TRUE(a.cells == b.cells);
  EXPECT_EQ(a.origin, b.origin);
  const auto dir = test::temp_dir("ot");
  test::write_file(dir / "geb079.ot", ot);
  const auto world = World::load((dir / "geb079.ot").string());
  EXPECT_EQ(world->dimension(), 3);
  EXPECT_DOUBLE_EQ(world->resolution(), 0.08);
}

TEST(BadOctomap, TruncatedAnywhereIsRefused) {
  for (const auto& [name, bytes] : {std::pair<std::string, std::string>{"geb079.bt", test::read_file(kGeb)},
                                    std::pair<std::string, std::string>{"geb079.ot", geb079_as_ot()}}) {
    const std::size_t start = data_offset(bytes);
    for (std::size_t cut : {std::size_t{0}, std::size_t{10}, start - 3, start, start + 1, start + 777,
                            bytes.size() / 2, bytes.size() - 5, bytes.size() - 1}) {
      try {
        decode_octomap(bytes.substr(0, cut), name);
        FAIL() << name << " truncated to " << cut << " bytes loaded";
      } catch (const MapError& e) {
        EXPECT_NE(std::string(e.what()).find(name), std::string::npos);
      }
    }
    EXPECT_THROW(decode_octomap(bytes + "x", name), MapError) << "trailing byte";
  }
}

TEST(BadOctomap, BitFlipsNeverCrashAndStructuralOnesAreRefused) {
  const std::string bt = test::read_file(kGeb);
  const std::size_t start = data_offset(bt);
  int refused = 0, tried = 0;
  for (std::size_t pos = start; pos < bt.size(); pos += 997) {
    for (int bit : {0, 3, 6}) {
      std::string flipped = bt;
      flipped[pos] = static_cast<char>(flipped[pos] ^ (1 << bit));
      ++tried;
      try {
        decode_octomap(flipped, "flipped.bt");
      } catch (const MapError&) {
        ++refused;
      }
    }
  }
  // A flip between a free and an occupied leaf is a consistent tree; flips that change the structure are refused.
  EXPECT_GT(refused, tried / 3) << refused << " of " << tried;
  // The first child-flag byte of the root: turning a child that has children into a leaf breaks the node count.
  std::string flipped = bt;
  flipped[start] = static_cast<char>(flipped[start] ^ 1);
  EXPECT_THROW(decode_octomap(flipped, "flipped.bt"), MapError);
  // Header bit flips.
  std::string header = bt;
  header[header.find("size ") + 5] ^= 0x08;
  EXPECT_THROW(decode_octomap(header, "flipped.bt"), MapError);
}

TEST(BadOctomap, OtBitFlipsNeverCrash) {
  const std::string ot = geb079_as_ot();
  const std::size_t start = data_offset(ot);
  int refused = 0;
  for (std::size_t pos = start + 4; pos < ot.size(); pos += 5 * 401) {
    std::string flipped = ot;
    flipped[pos] = static_cast<char>(flipped[pos] ^ 0x11);  // a children byte
    try {
      decode_octomap(flipped, "flipped.ot");
    } catch (const MapError&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
}

TEST(BadOctomap, HugeSpanIsRefusedBeforeAllocating) {
  // A root whose only child is an occupied leaf at depth 1: 32768^3 voxels.
  const std::string bt = "# Octomap OcTree binary file\nid OcTree\nsize 2\nres 0.1\ndata\n" + std::string("\x02\x00", 2);
  try {
    decode_octomap(bt, "huge.bt");
    FAIL();
  } catch (const MapError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace herd::maps

// PCD reader: ascii / binary / binary_compressed (LZF) decode the same cloud, clear errors on bad
// files, and the real OpenCalib clouds in ../shared/data decode to the point counts their
// provenance states with rings ordered by elevation (a scrambled decode would not be).
#include "drivers/io/input_error.hpp"
#include "drivers/io/text_file.hpp"
#include "drivers/pcd/lzf.hpp"
#include "drivers/pcd/pcd_reader.hpp"
#include "tests/test_support.hpp"

#include <cmath>
#include <cstring>
#include <map>

namespace galibr::drivers {
namespace {

std::vector<std::uint8_t> bytes_of(const std::string& s) { return std::vector<std::uint8_t>(s.begin(), s.end()); }

const char* kHeader =
    "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity ring\nSIZE 4 4 4 4 2\n"
    "TYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n";

struct P {
  float x, y, z, i;
  std::uint16_t ring;
};
const P kPoints[3] = {{1.5f, -2.25f, 0.125f, 10, 3}, {4, 5, 6, 20, 7}, {-1, 0.5f, 2, 30, 63}};

void expect_cloud(const PcdCloud& c) {
  ASSERT_EQ(c.points.size(), 3u);
  ASSERT_EQ(c.intensity.size(), 3u);
  ASSERT_EQ(c.ring.size(), 3u);
  EXPECT_TRUE(c.time.empty());
  for (int k = 0; k < 3; ++k) {
    EXPECT_FLOAT_EQ(c.points[k].x(), kPoints[k].x);
    EXPECT_FLOAT_EQ(c.points[k].y(), kPoints[k].y);
    EXPECT_FLOAT_EQ(c.points[k].z(), kPoints[k].z);
    EXPECT_FLOAT_EQ(c.intensity[k], kPoints[k].i);
    EXPECT_EQ(c.ring[k], kPoints[k].ring);
  }
}

template <class T>
void put(std::vector<std::uint8_t>& out, T v) {
  const auto* b = reinterpret_cast<const std::uint8_t*>(&v);
  out.insert(out.end(), b, b + sizeof v);
}

// A valid LZF stream of literal runs only (<= 32 bytes each).
std::vector<std::uint8_t> lzf_literals(const std::vector<std::uint8_t>& raw) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < raw.size(); i += 32) {
    const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
    out.push_back(static_cast<std::uint8_t>(n - 1));
    out.insert(out.end(), raw.begin() + static_cast<long>(i), raw.begin() + static_cast<long>(i + n));
  }
  return out;
}

TEST(Lzf, BackReferencesCopyOverlappingRuns) {
  // "abc" literal, then 6 bytes from 3 back ("abcabc"), then 12 bytes from 1 back (long form).
  const std::uint8_t in[] = {2, 'a', 'b', 'c', (4 << 5) | 0, 2, (7 << 5) | 0, 12 - 2 - 7, 0};
  std::uint8_t out[21];
  std::string error;
  ASSERT_TRUE(lzf_decompress(in, sizeof in, out, sizeof out, &error)) << error;
  EXPECT_EQ(std::string(reinterpret_cast<char*>(out), sizeof out), "abcabcabc" + std::string(12, 'c'));
}

TEST(Lzf, CorruptStreamsAreRefusedWithTheOffset) {
  std::uint8_t out[16];
  std::string error;
  const std::uint8_t before_start[] = {0, 'a', (1 << 5) | 0, 5};  // distance 6 with 1 byte written
  EXPECT_FALSE(lzf_decompress(before_start, sizeof before_start, out, sizeof out, &error));
  EXPECT_NE(error.find("before the start"), std::string::npos) << error;
  const std::uint8_t truncated[] = {5, 'a', 'b'};
  EXPECT_FALSE(lzf_decompress(truncated, sizeof truncated, out, sizeof out, &error));
  EXPECT_NE(error.find("past the end"), std::string::npos) << error;
  const std::uint8_t short_out[] = {1, 'a', 'b'};
  EXPECT_FALSE(lzf_decompress(short_out, sizeof short_out, out, sizeof out, &error));
  EXPECT_NE(error.find("declares 16"), std::string::npos) << error;
}

TEST(PcdReader, AsciiBinaryAndCompressedGiveTheSameCloud) {
  std::string ascii = std::string(kHeader) + "DATA ascii\n";
  for (const auto& p : kPoints)
    ascii += std::to_string(p.x) + " " + std::to_string(p.y) + " " + std::to_string(p.z) + " " + std::to_string(p.i) + " " +
             std::to_string(p.ring) + "\n";
  expect_cloud(parse_pcd(bytes_of(ascii), "a.pcd"));

  auto binary = bytes_of(std::string(kHeader) + "DATA binary\n");
  for (const auto& p : kPoints) put(binary, p.x), put(binary, p.y), put(binary, p.z), put(binary, p.i), put(binary, p.ring);
  const PcdCloud b = parse_pcd(binary, "b.pcd");
  expect_cloud(b);
  EXPECT_EQ(b.data_format, "binary");

  std::vector<std::uint8_t> soa;  // field after field, as PCL stores binary_compressed
  for (const auto& p : kPoints) put(soa, p.x);
  for (const auto& p : kPoints) put(soa, p.y);
  for (const auto& p : kPoints) put(soa, p.z);
  for (const auto& p : kPoints) put(soa, p.i);
  for (const auto& p : kPoints) put(soa, p.ring);
  const auto packed = lzf_literals(soa);
  auto compressed = bytes_of(std::string(kHeader) + "DATA binary_compressed\n");
  put(compressed, static_cast<std::uint32_t>(packed.size()));
  put(compressed, static_cast<std::uint32_t>(soa.size()));
  compressed.insert(compressed.end(), packed.begin(), packed.end());
  expect_cloud(parse_pcd(compressed, "c.pcd"));
}

TEST(PcdReader, NonFinitePointsAreDroppedAndCounted) {
  const std::string s =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\nnan nan nan\n1 2 3\n";
  const PcdCloud c = parse_pcd(bytes_of(s), "holes.pcd");
  ASSERT_EQ(c.points.size(), 1u);
  EXPECT_EQ(c.dropped_non_finite, 1u);
  EXPECT_FLOAT_EQ(c.points[0].z(), 3.0f);
}

void expect_error(const std::string& file, const std::string& needle) {
  try {
    parse_pcd(bytes_of(file), "bad.pcd");
    ADD_FAILURE() << "accepted a bad file, expected an error containing '" << needle << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.pcd"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(PcdReader, BadFilesNameTheFileAndWhatIsWrong) {
  const std::string head = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";
  expect_error("FIELDS x y z\nSIZE 4 4 4\n", "no DATA line");
  expect_error(head + "DATA lzma\n", "expected ascii, binary or binary_compressed");
  expect_error("FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n", "x, y and z are required");
  expect_error("FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n", "SIZE has 2 entries for 3 FIELDS");
  expect_error("FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n", "expected F 4/8");
  expect_error(head + "DATA ascii\n1 2 3\n", "holds 1 points, the header declares 2");
  expect_error(head + "DATA ascii\n1 2 3\n4 five 6\n", "'five' is not a number");
  expect_error(head + "DATA ascii\n1 2 3\n4 5\n", "point 1 has 2 values");
  expect_error(head + "DATA binary\n" + std::string(20, '\0'), "24");
  expect_error("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 2\nDATA ascii\n", "WIDTH x HEIGHT = 3 but POINTS = 2");
  std::string comp = head + "DATA binary_compressed\n";
  auto b = bytes_of(comp);
  put(b, std::uint32_t{4});
  put(b, std::uint32_t{24});
  const std::uint8_t corrupt[] = {0, 1, (1 << 5), 9};
  b.insert(b.end(), corrupt, corrupt + 4);
  try {
    parse_pcd(b, "bad.pcd");
    ADD_FAILURE() << "accepted corrupt LZF";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
  }
}

TEST(PcdReaderShared, OpenCalibCloudsDecodeWithRingsOrderedByElevation) {
  GALIBR_REQUIRE_SHARED("single_frames_pjlab");
  const auto root = test::shared_data() / "single_frames_pjlab";
  const std::map<std::string, std::size_t> expected = {{"auto_calib/data/calib.pcd", 85546},
                                                       {"auto_calib_v2.0/data/ours/1/calib.pcd", 101340},
                                                       {"manual_calib/data/0.pcd", 78238}};
  for (const auto& [rel, count] : expected) {
    const PcdCloud c = read_pcd(root / rel);
    EXPECT_EQ(c.points.size() + c.dropped_non_finite, count) << rel;
    if (c.ring.empty()) continue;
    // Mean elevation per ring: a ring is one laser, so the means must be strictly monotonic in the
    // ring index (either direction); a mis-decoded block (wrong field offset or LZF error) scrambles it.
    std::map<int, std::pair<double, int>> by_ring;
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const auto& p = c.points[i];
      auto& e = by_ring[c.ring[i]];
      e.first += std::atan2(p.z(), std::hypot(p.x(), p.y()));
      ++e.second;
    }
    ASSERT_GE(by_ring.size(), 16u) << rel;
    int up = 0, down = 0;
    double prev = 0;
    bool first = true;
    for (const auto& [ring, e] : by_ring) {
      const double m = e.first / e.second;
      if (!first) (m > prev ? up : down)++;
      prev = m;
      first = false;
    }
    EXPECT_TRUE(up == 0 || down == 0) << rel << ": " << up << " rings up, " << down << " down";
    ASSERT_EQ(c.time.size(), c.points.size()) << rel;
  }
}

}  // namespace
}  // namespace galibr::drivers

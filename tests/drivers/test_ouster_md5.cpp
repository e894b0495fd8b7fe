// MD5 against the RFC 1321 test suite (appendix A.5), plus chunked updates.
#include "drivers/ouster/md5.hpp"

#include <gtest/gtest.h>

#include <string>

using galibr::drivers::ouster::Md5;
using galibr::drivers::ouster::md5_hex;

namespace {
std::string md5_of(const std::string& s) { return md5_hex(s.data(), s.size()); }
}  // namespace

TEST(OusterMd5, Rfc1321Vectors) {
  EXPECT_EQ(md5_of(""), "d41d8cd98f00b204e9800998ecf8427e");
  EXPECT_EQ(md5_of("a"), "0cc175b9c0f1b6a831c399e269772661");
  EXPECT_EQ(md5_of("abc"), "900150983cd24fb0d6963f7d28e17f72");
  EXPECT_EQ(md5_of("message digest"), "f96b697d7cb7938d525a2f31aaf161d0");
  EXPECT_EQ(md5_of("abcdefghijklmnopqrstuvwxyz"), "c3fcd3d76192e4007dfb496cca67e13b");
  EXPECT_EQ(md5_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"),
            "d174ab98d277d9f5a5611c2c9f419d9f");
  EXPECT_EQ(md5_of("12345678901234567890123456789012345678901234567890123456789012345678901234567890"),
            "57edf4a22be3c955ac49da2e2107b67a");
}

TEST(OusterMd5, ChunkedUpdatesEqualOneShot) {
  std::string data;
  for (int i = 0; i < 1000; ++i) data += static_cast<char>(i * 31 + 7);
  for (std::size_t chunk : {1u, 3u, 63u, 64u, 65u, 200u}) {
    Md5 m;
    for (std::size_t off = 0; off < data.size(); off += chunk)
      m.update(data.data() + off, std::min(chunk, data.size() - off));
    EXPECT_EQ(m.hex_digest(), md5_of(data)) << "chunk " << chunk;
  }
}

TEST(OusterMd5, DigestReferenceClosedForm) {
  // ouster_digest.md §6: MD5 of u16 0..1023 (MEASUREMENT_ID of a complete 1024-column frame).
  std::vector<std::uint16_t> ids(1024);
  for (int i = 0; i < 1024; ++i) ids[i] = static_cast<std::uint16_t>(i);
  EXPECT_EQ(md5_hex(ids.data(), ids.size() * 2), "ab4e111268cce8326714d9308aafd5fe");
}

#pragma once
// MD5 (RFC 1321), used to reproduce the ouster-sdk test-capture digests.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace galibr::drivers::ouster {

class Md5 {
 public:
  Md5();
  void update(const void* data, std::size_t size);
  std::array<std::uint8_t, 16> digest();  // finalises; the object must not be updated after
  std::string hex_digest();               // lowercase hex of digest()

 private:
  void block(const std::uint8_t* p);
  std::array<std::uint32_t, 4> s_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t length_ = 0;  // bytes
};

std::string md5_hex(const void* data, std::size_t size);

}  // namespace galibr::drivers::ouster

#include "drivers/pcd/lzf.hpp"

#include <cstring>

namespace galibr::drivers {

bool lzf_decompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out, std::size_t out_size,
                    std::string* error) {
  std::size_t ip = 0, op = 0;
  auto fail = [&](const std::string& what) {
    if (error) *error = what + " at input byte " + std::to_string(ip);
    return false;
  };
  while (ip < in_size) {
    const std::size_t ctrl = in[ip++];
    if (ctrl < 32) {  // literal run
      const std::size_t n = ctrl + 1;
      if (ip + n > in_size) return fail("literal run of " + std::to_string(n) + " bytes past the end of the data");
      if (op + n > out_size) return fail("literal run past the declared uncompressed size");
      std::memcpy(out + op, in + ip, n);
      ip += n;
      op += n;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in_size) return fail("back-reference length byte missing");
      len += in[ip++];
    }
    if (ip >= in_size) return fail("back-reference distance byte missing");
    const std::size_t distance = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
    len += 2;
    if (distance > op) return fail("back-reference before the start of the output");
    if (op + len > out_size) return fail("back-reference past the declared uncompressed size");
    // Byte by byte: the source may overlap the bytes being written (runs).
    for (std::size_t i = 0; i < len; ++i, ++op) out[op] = out[op - distance];
  }
  if (op != out_size) {
    if (error)
      *error = "data decodes to " + std::to_string(op) + " bytes, the header declares " + std::to_string(out_size);
    return false;
  }
  return true;
}

}  // namespace galibr::drivers

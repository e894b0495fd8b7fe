#pragma once
// LZF decompression (Marc Lehmann's liblzf format, as used by PCL's `binary_compressed` PCD files),
// written from the format description: a control byte c < 32 starts a literal run of c + 1 bytes;
// otherwise the top 3 bits are a length (7 = "read one more length byte and add it"), the low 5 bits
// and the next byte a back-reference distance - 1, and length + 2 bytes are copied from that far back.
#include <cstddef>
#include <cstdint>
#include <string>

namespace galibr::drivers {

// Decompresses in[0..in_size) into out[0..out_size); true when the stream decodes to exactly
// out_size bytes. On failure `error` says what was wrong (truncated run, reference before the
// start, output overrun) and the byte offset in the input where it happened.
bool lzf_decompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out, std::size_t out_size,
                    std::string* error);

}  // namespace galibr::drivers

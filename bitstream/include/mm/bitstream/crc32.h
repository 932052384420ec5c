// CRC-32 as in ISO-HDLC / PNG / zlib: reflected polynomial 0xEDB88320,
// initial value and final XOR 0xFFFFFFFF (spec.md 3.2).
#pragma once

#include <cstddef>
#include <cstdint>

namespace mm::bs {

std::uint32_t crc32(const std::uint8_t* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace mm::bs

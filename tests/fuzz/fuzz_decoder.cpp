// libFuzzer target: the whole decoder through its C API, one thread.
#include "fuzz_decode.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mm::fuzz::decode_all(data, size, 1);
  return 0;
}

// libFuzzer target: the streaming C API, the stream sent in pieces whose
// sizes come from the input, checked against mmdec_open (fuzz_pieces.h).
#include "fuzz_pieces.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mm::fuzz::fuzz_pieces(data, size, 1);
  return 0;
}

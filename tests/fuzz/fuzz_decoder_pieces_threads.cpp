// libFuzzer target: fuzz_decoder_pieces with n_threads = 2 for the streaming
// context, still checked against a one-thread mmdec_open: results never
// depend on n_threads (mmdec.h).
#include "fuzz_pieces.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  mm::fuzz::fuzz_pieces(data, size, 2);
  return 0;
}

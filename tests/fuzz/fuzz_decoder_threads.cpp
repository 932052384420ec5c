// libFuzzer target: the decoder with two threads (dav1d's workers), which
// must give exactly what one thread gives (mmdec.h: results never depend on
// n_threads), errors included.
#include "fuzz_decode.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const mm::fuzz::Outcome two = mm::fuzz::decode_all(data, size, 2);
  const mm::fuzz::Outcome one = mm::fuzz::decode_all(data, size, 1);
  if (two.open_rc != one.open_rc || two.count != one.count)
    mm::fuzz::fail("two threads open the stream differently from one");
  for (int i = 0; i < one.count; ++i)
    if (two.rc[i] != one.rc[i] || two.hash[i] != one.hash[i])
      mm::fuzz::fail("two threads decode a frame differently from one");
  return 0;
}

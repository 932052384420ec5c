// libFuzzer target: mm::bs::ArithDecoder alone. The input's first byte is
// the length L of a symbol program, the next L bytes the program (one byte a
// symbol, see Op), the rest the arithmetic-coded data. The program is decoded
// until it ends or the decoder fails, with the decoder's promises checked on
// the way; then the symbols decoded are encoded again and must decode to the
// same symbols, from exactly the encoder's bytes.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "fuzz_util.h"
#include "mm/bitstream/arith_coder.h"

namespace {

using mm::bs::ArithContext;
using mm::bs::ArithDecoder;
using mm::bs::ArithEncoder;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz: %s\n", what);
  std::abort();
}

// A program byte: kind in the low 3 bits, argument in the high 5. Kinds 0-2
// are context-coded bits (three of eight, so that most symbols adapt a
// context), 3 a bypass bit, 4 bits(arg % 25), 5 ue and 6 se with one of four
// context sets, 7 repeats the previous symbol 4 * (arg + 1) times, which
// reaches the long runs that move Count and P to their limits.
enum Kind : std::uint8_t { kBit0, kBit1, kBit2, kBypass, kBits, kUe, kSe, kRepeat };

constexpr int kBitContexts = 16;
constexpr int kSets = 4;
constexpr std::size_t kMaxSymbols = 1 << 16;

struct Contexts {
  ArithContext bit[kBitContexts];
  mm::bs::UnsignedContexts ue[kSets];
  mm::bs::SignedContexts se[kSets];
};

struct Symbol {
  Kind kind;
  std::uint8_t arg;  // context index or bit count
  std::int64_t value;
};

Symbol op(std::uint8_t b) {
  const Kind k = Kind(b & 7);
  const std::uint8_t a = std::uint8_t(b >> 3);
  switch (k) {
    case kBit0:
    case kBit1:
    case kBit2: return {kBit0, std::uint8_t(a % kBitContexts), 0};
    case kBits: return {kBits, std::uint8_t(a % 25), 0};
    case kUe:
    case kSe: return {k, std::uint8_t(a % kSets), 0};
    default: return {k, a, 0};
  }
}

void check_context(const ArithContext& c) {
  if (c.p < 1 || c.p > 32767) fail("P left [1, 32767]");
  if (c.count > mm::bs::kArithMaxCount) fail("Count passed its limit");
}

void check_contexts(const Contexts& c) {
  for (const ArithContext& x : c.bit) check_context(x);
  for (int s = 0; s < kSets; ++s) {
    for (const ArithContext& x : c.ue[s].prefix) check_context(x);
    check_context(c.se[s].nonzero);
    check_context(c.se[s].sign);
    for (const ArithContext& x : c.se[s].mag.prefix) check_context(x);
  }
}

std::int64_t decode(ArithDecoder& d, Contexts& c, const Symbol& s) {
  switch (s.kind) {
    case kBit0: return d.bit(c.bit[s.arg]);
    case kBypass: return d.bypass();
    case kBits: return d.bits(s.arg);
    case kUe: return d.ue(c.ue[s.arg]);
    case kSe: return d.se(c.se[s.arg]);
    default: fail("no such symbol");
  }
}

bool in_range(const Symbol& s, std::int64_t v) {
  switch (s.kind) {
    case kBit0:
    case kBypass: return v == 0 || v == 1;
    case kBits: return v >= 0 && v < (std::int64_t(1) << s.arg);
    case kUe: return v >= 0 && v <= mm::bs::kArithMaxUe;
    case kSe: return v >= -mm::bs::kArithMaxSe && v <= mm::bs::kArithMaxSe;
    default: return false;
  }
}

void encode(ArithEncoder& e, Contexts& c, const Symbol& s) {
  switch (s.kind) {
    case kBit0: e.bit(c.bit[s.arg], int(s.value)); break;
    case kBypass: e.bypass(int(s.value)); break;
    case kBits: e.bits(std::uint32_t(s.value), s.arg); break;
    case kUe: e.ue(c.ue[s.arg], std::uint32_t(s.value)); break;
    case kSe: e.se(c.se[s.arg], std::int32_t(s.value)); break;
    default: fail("no such symbol");
  }
}

// The program expanded: repeats unrolled, at most kMaxSymbols symbols.
std::vector<Symbol> expand(const std::uint8_t* p, std::size_t n) {
  std::vector<Symbol> out;
  for (std::size_t i = 0; i < n && out.size() < kMaxSymbols; ++i) {
    const Symbol s = op(p[i]);
    if (s.kind != kRepeat) {
      out.push_back(s);
    } else if (!out.empty()) {
      const Symbol last = out.back();
      for (int r = 0; r < 4 * (s.arg + 1) && out.size() < kMaxSymbols; ++r) out.push_back(last);
    }
  }
  return out;
}

bool same(const ArithContext& a, const ArithContext& b) {
  return a.p == b.p && a.count == b.count;
}

bool same_contexts(const Contexts& a, const Contexts& b, bool all) {
  for (int i = 0; i < kBitContexts; ++i)
    if (!same(a.bit[i], b.bit[i])) return false;
  if (!all) return true;
  for (int s = 0; s < kSets; ++s) {
    for (int k = 0; k < mm::bs::kArithEgPrefixContexts; ++k)
      if (!same(a.ue[s].prefix[k], b.ue[s].prefix[k]) || !same(a.se[s].mag.prefix[k], b.se[s].mag.prefix[k]))
        return false;
    if (!same(a.se[s].nonzero, b.se[s].nonzero) || !same(a.se[s].sign, b.se[s].sign)) return false;
  }
  return true;
}

bool known_message(const char* m, std::size_t size, std::uint64_t pos) {
  if (!std::strcmp(m, "arithmetic-coded data is corrupt") ||
      !std::strcmp(m, "arithmetic-coded value is too large"))
    return true;
  if (!std::strcmp(m, "arithmetic-coded data is truncated")) return pos > size;
  char expected[96];
  std::snprintf(expected, sizeof expected, "arithmetic-coded data has %llu bytes after its end",
                static_cast<unsigned long long>(size - pos));
  return pos < size && !std::strcmp(m, expected);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::size_t program_size = data[0] < size - 1 ? data[0] : size - 1;
  const std::vector<Symbol> program = expand(data + 1, program_size);
  const mm::fuzz::HeapBytes coded(data + 1 + program_size, size - 1 - program_size);

  ArithDecoder d(coded.data(), coded.size());
  Contexts c;
  std::vector<Symbol> decoded;
  bool failed_in_symbol = false;
  for (const Symbol& s : program) {
    if (!d.ok()) break;
    const std::uint64_t before = d.position();
    Symbol out = s;
    out.value = decode(d, c, s);
    if (!in_range(s, out.value)) fail("a decoded value is out of its range");
    if (d.position() < before) fail("the position went back");
    if (!d.ok()) {
      failed_in_symbol = true;
      if (out.value != 0) fail("a failed read returned a value");
      break;
    }
    decoded.push_back(out);
  }
  check_contexts(c);

  const bool was_ok = d.ok();
  const std::uint64_t end = d.position();
  const bool finished = d.finish();
  if (finished != d.ok()) fail("finish() does not return ok()");
  if (finished && (!was_ok || end != coded.size())) fail("finish() accepts a payload not read exactly");
  if (was_ok && !finished && end == coded.size()) fail("finish() rejects a payload read exactly");
  if (d.ok() != (*d.error() == '\0')) fail("ok() and error() disagree");
  if (!d.ok() && !known_message(d.error(), coded.size(), d.position()))
    fail("an error without its reference message");
  if (!d.ok()) {
    // Sticky: nothing more is read.
    const std::uint64_t pos = d.position();
    ArithContext x;
    if (d.bit(x) != 0 || d.bypass() != 0 || d.position() != pos || x.p != mm::bs::kArithProbInit)
      fail("a read after an error did something");
  }

  ArithEncoder e;
  Contexts ce;
  for (const Symbol& s : decoded) encode(e, ce, s);
  const std::vector<std::uint8_t> again = e.finish();
  // The byte count follows from the symbols alone, so a payload decoded
  // exactly has the size of its re-encoding.
  if (finished && again.size() != coded.size()) fail("the re-encoding has another size");
  const mm::fuzz::HeapBytes copy(again);
  ArithDecoder d2(copy.data(), copy.size());
  Contexts c2;
  for (const Symbol& s : decoded)
    if (decode(d2, c2, s) != s.value) fail("the re-encoded symbols decode differently");
  if (!failed_in_symbol && was_ok && d2.position() != end) fail("the re-encoding is read at another pace");
  if (!d2.finish()) fail("the re-encoding does not decode exactly");
  // A failed ue() or se() adapted its contexts for a symbol not re-encoded.
  if (!same_contexts(c, c2, !failed_in_symbol)) fail("the re-decoding adapts the contexts differently");
  if (!same_contexts(ce, c2, true)) fail("the encoder adapts the contexts unlike the decoder");
  return 0;
}

# The second decoder's arithmetic decoder (mmdec_arith.py) against the reference encoder's
# bytes: the known-answer vectors of tests/arith_coder_test.cpp (which asserts that the C++
# encoder writes exactly these bytes), then the failure modes, and round trips through a
# port of the encoder of the definition (informative, test-only).
# Run: python3 -m pytest conformance/second_decoder/test_mmdec_arith.py
import os, random, sys, unittest
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mmdec_arith import ArithDecoder, Ctx, UeCtx, SeCtx, PROB_BITS, PROB_ONE, TOP

# The symbol program of the known-answer vector, as in tests/arith_coder_test.cpp:
# (kind, context name, value); contexts A (bit), U (ue), S (se).
KAT_PROGRAM = ([("bit", "A", 1), ("bit", "A", 0), ("bit", "A", 0), ("bypass", None, 1), ("bits6", None, 0x2D),
                ("ue", "U", 0), ("ue", "U", 5), ("se", "S", -3), ("se", "S", 0), ("se", "S", 1000)] +
               [("bit", "A", 0)] * 40 + [("bit", "A", 1), ("ue", "U", (1 << 25) - 2), ("se", "S", -((1 << 25) - 1))])
KAT_BYTES = bytes.fromhex("00 98 4f 9b cf 54 3f 91 c3 ee 76 f2 df ff fd cc 1d a9 da 30 00 00".replace(" ", ""))
# One 1 bit with a fresh context, by hand: Bound = (0xFFFFFFFF >> 15) * 16384 = 0x7FFFC000 = Low.
ONE_BIT_BYTES = bytes([0x00, 0x7F, 0xFF, 0xC0, 0x00])

class Encoder:
    def __init__(s): s.low = 0; s.range = 0xFFFFFFFF; s.cache = 0; s.cache_size = 1; s.out = bytearray()
    def shift_low(s):
        if (s.low & 0xFFFFFFFF) < 0xFF000000 or (s.low >> 32) != 0:
            carry = s.low >> 32; temp = s.cache
            while True:
                s.out.append((temp + carry) & 0xFF); temp = 0xFF
                s.cache_size -= 1
                if s.cache_size == 0: break
            s.cache = (s.low >> 24) & 0xFF
        s.cache_size += 1
        s.low = (s.low & 0x00FFFFFF) << 8
    def encode(s, bound, b):
        if b == 0: s.range = bound
        else: s.low += bound; s.range -= bound
        while s.range < TOP: s.range <<= 8; s.shift_low()
    def bit(s, c, b):
        rate = 3 + (c.count >= 16) + (c.count >= 32)
        s.encode((s.range >> PROB_BITS) * c.p, b)
        c.p = c.p + ((PROB_ONE - c.p) >> rate) if b == 0 else c.p - (c.p >> rate)
        if c.count < 32: c.count += 1
    def bypass(s, b): s.encode((s.range >> PROB_BITS) * 16384, b)
    def bits(s, v, n):
        for i in range(n - 1, -1, -1): s.bypass((v >> i) & 1)
    def ue(s, c, v):
        n = (v + 1).bit_length() - 1
        for k in range(n): s.bit(c.prefix[min(k, 7)], 1)
        s.bit(c.prefix[min(n, 7)], 0)
        s.bits(v + 1 - (1 << n), n)
    def se(s, c, v):
        s.bit(c.nonzero, int(v != 0))
        if v == 0: return
        s.bit(c.sign, int(v < 0))
        s.ue(c.mag, abs(v) - 1)
    def finish(s):
        for _ in range(5): s.shift_low()
        return bytes(s.out)

def fresh_contexts(): return {"A": Ctx(), "U": UeCtx(), "S": SeCtx()}

def encode_program(program):
    e = Encoder(); ctx = fresh_contexts()
    for kind, name, v in program:
        if kind == "bit": e.bit(ctx[name], v)
        elif kind == "bypass": e.bypass(v)
        elif kind == "bits6": e.bits(v, 6)
        elif kind == "ue": e.ue(ctx[name], v)
        else: e.se(ctx[name], v)
    return e.finish()

def decode_program(data, program):
    d = ArithDecoder(data); ctx = fresh_contexts(); out = []
    for kind, name, _ in program:
        if kind == "bit": out.append(d.bit(ctx[name]))
        elif kind == "bypass": out.append(d.bypass())
        elif kind == "bits6": out.append(d.bits(6))
        elif kind == "ue": out.append(d.ue(ctx[name]))
        else: out.append(d.se(ctx[name]))
    return d, out

class KnownAnswer(unittest.TestCase):
    def test_reference_encoder_bytes_decode_to_the_program(self):
        d, out = decode_program(KAT_BYTES, KAT_PROGRAM)
        self.assertEqual(out, [v for _, _, v in KAT_PROGRAM])
        self.assertTrue(d.finish(), d.error)
        self.assertEqual(d.position(), len(KAT_BYTES))
        self.assertEqual(d.code, 0)   # the encoder flushes Low itself

    def test_encoder_port_writes_the_same_bytes(self):
        self.assertEqual(encode_program(KAT_PROGRAM), KAT_BYTES)

    def test_one_bit_by_hand(self):
        d = ArithDecoder(ONE_BIT_BYTES)
        self.assertEqual(d.bit(Ctx()), 1)
        self.assertTrue(d.finish(), d.error)
        self.assertEqual(encode_program([("bit", "A", 1)]), ONE_BIT_BYTES)
        self.assertEqual(encode_program([]), bytes(5))

class Errors(unittest.TestCase):
    def test_first_byte_not_zero(self):
        d = ArithDecoder(b"\x01\x00\x00\x00\x00")
        self.assertFalse(d.ok()); self.assertEqual(d.error, "arithmetic-coded data is corrupt")
        self.assertEqual(d.bit(Ctx()), 0); self.assertFalse(d.finish())

    def test_code_all_ones(self):
        d = ArithDecoder(b"\x00\xff\xff\xff\xff")
        self.assertEqual(d.error, "arithmetic-coded data is corrupt")

    def test_shorter_than_five_bytes(self):
        for n in range(5):
            self.assertEqual(ArithDecoder(bytes(n)).error, "arithmetic-coded data is truncated")

    def test_cut_short(self):
        d, out = decode_program(KAT_BYTES[:-1], KAT_PROGRAM)
        self.assertTrue(d.ok())
        self.assertFalse(d.finish()); self.assertEqual(d.error, "arithmetic-coded data is truncated")

    def test_trailing_bytes(self):
        d, out = decode_program(KAT_BYTES + b"\x00\x00\x07", KAT_PROGRAM)
        self.assertEqual(out, [v for _, _, v in KAT_PROGRAM])
        self.assertFalse(d.finish()); self.assertEqual(d.error, "arithmetic-coded data has 3 bytes after its end")

    def test_prefix_of_25_ones(self):
        e = Encoder(); u = UeCtx()
        for k in range(25): e.bit(u.prefix[min(k, 7)], 1)
        d = ArithDecoder(e.finish())
        self.assertEqual(d.ue(UeCtx()), 0)
        self.assertEqual(d.error, "arithmetic-coded value is too large")

class RoundTrip(unittest.TestCase):
    def test_random_programs(self):
        rng = random.Random(1)
        for trial in range(20):
            skew = rng.choice([0.5, 0.9, 0.999])
            prog = []
            for _ in range(2000):
                r = rng.random()
                if r < 0.7: prog.append(("bit", "A", int(rng.random() > skew)))
                elif r < 0.8: prog.append(("bypass", None, rng.getrandbits(1)))
                elif r < 0.85: prog.append(("bits6", None, rng.getrandbits(6)))
                elif r < 0.93: prog.append(("ue", "U", rng.getrandbits(rng.randint(0, 25)) % ((1 << 25) - 1)))
                else: prog.append(("se", "S", rng.randint(-(1 << 25) + 1, (1 << 25) - 1) >> rng.randint(0, 25)))
            data = encode_program(prog)
            d, out = decode_program(data, prog)
            self.assertEqual(out, [v for _, _, v in prog])
            self.assertTrue(d.finish(), d.error)

if __name__ == "__main__":
    unittest.main()

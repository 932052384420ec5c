# The adaptive binary arithmetic decoder of bitstream 2.0 (spec.md, "Arithmetic decoding"),
# written from the definition alone for the second decoder. Errors are sticky as in the
# reference decoder: after the first one every read returns 0 and error holds its message.
# Speed: one method call per bit, the state in plain ints, the loop-invariant ones in locals.
PROB_BITS = 15
PROB_ONE = 1 << PROB_BITS
PROB_INIT = 16384
TOP = 1 << 24
MAX_EG_PREFIX = 24
EG_PREFIX_CONTEXTS = 8
MASK32 = 0xFFFFFFFF

class Ctx:
    __slots__ = ("p", "count")
    def __init__(s): s.p = PROB_INIT; s.count = 0

class UeCtx:
    __slots__ = ("prefix",)
    def __init__(s): s.prefix = [Ctx() for _ in range(EG_PREFIX_CONTEXTS)]

class SeCtx:
    __slots__ = ("nonzero", "sign", "mag")
    def __init__(s): s.nonzero = Ctx(); s.sign = Ctx(); s.mag = UeCtx()

class ArithDecoder:
    def __init__(s, data):
        s.data = bytes(data); s.size = len(s.data); s.pos = 0; s.error = ""
        s.range = 0xFFFFFFFF
        first = s._next_byte()
        code = 0
        for _ in range(4): code = ((code << 8) | s._next_byte()) & MASK32
        s.code = code
        if s.size < 5: s._fail("arithmetic-coded data is truncated")
        elif first != 0 or code == 0xFFFFFFFF: s._fail("arithmetic-coded data is corrupt")

    def _next_byte(s):              # reads past the end give 0 and still count
        p = s.pos; s.pos = p + 1
        return s.data[p] if p < s.size else 0

    def _fail(s, msg):
        if not s.error: s.error = msg

    def ok(s): return not s.error

    def position(s): return s.pos

    def _normalise(s, rng, code):
        data = s.data; size = s.size; pos = s.pos
        while rng < TOP:
            rng = (rng << 8) & MASK32
            code = ((code << 8) | (data[pos] if pos < size else 0)) & MASK32
            pos += 1
        s.pos = pos; s.range = rng; s.code = code

    def bit(s, c):
        if s.error: return 0
        rng = s.range; code = s.code; p = c.p; n = c.count
        rate = 3 + (n >= 16) + (n >= 32)
        bound = (rng >> PROB_BITS) * p
        if code < bound:
            rng = bound; c.p = p + ((PROB_ONE - p) >> rate); b = 0
        else:
            code -= bound; rng -= bound; c.p = p - (p >> rate); b = 1
        if n < 32: c.count = n + 1
        if rng < TOP: s._normalise(rng, code)
        else: s.range = rng; s.code = code
        return b

    def bypass(s):
        if s.error: return 0
        rng = s.range; code = s.code
        bound = (rng >> PROB_BITS) * 16384
        if code < bound: rng = bound; b = 0
        else: code -= bound; rng -= bound; b = 1
        if rng < TOP: s._normalise(rng, code)
        else: s.range = rng; s.code = code
        return b

    def bits(s, n):
        v = 0
        for _ in range(n): v = (v << 1) | s.bypass()
        return v

    def ue(s, c):
        n = 0
        prefix = c.prefix
        while s.bit(prefix[min(n, EG_PREFIX_CONTEXTS - 1)]) == 1:
            n += 1
            if n > MAX_EG_PREFIX:
                s._fail("arithmetic-coded value is too large")
                return 0
        v = (1 << n) - 1 + s.bits(n)
        return 0 if s.error else v

    def se(s, c):
        if s.bit(c.nonzero) == 0: return 0
        negative = s.bit(c.sign)
        m = s.ue(c.mag) + 1
        if s.error: return 0
        return -m if negative else m

    def finish(s):                  # Pos == Size after the last symbol of a payload
        if s.error: return False
        if s.pos > s.size: s._fail("arithmetic-coded data is truncated")
        elif s.pos < s.size: s._fail("arithmetic-coded data has %d bytes after its end" % (s.size - s.pos))
        return not s.error

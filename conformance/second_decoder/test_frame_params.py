# The second decoder's frame parameters of version 2.1 (spec.md 3.7, 4.10): blend(),
# predict() and record() of 4.10.1 against hand-computed values (FloorDiv of negative
# numerators included), face_endpoints(), coded_params() of 4.10.2 over bytes written by
# the test-only encoder of test_mmdec_arith.py, and scan() over small hand-made streams
# that mix raw and coded records. Run: python3 -m pytest conformance/second_decoder/test_frame_params.py
import os, struct, sys, unittest
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mmdec_spec import (ParamHistory, param_class, face_endpoints, coded_params, scan, crc32, proj_ok)
from mmdec_arith import SeCtx
from test_mmdec_arith import Encoder

def pset(v): return (list(v[:9]), list(v[9:]))            # 12 coefficients -> (m, e)
def q12(v): return struct.pack("<12q", *v)
def face_payload(fid, sc, mm, E, ids=None, tail=b""):      # E[s][j]: 12 coefficients
    p = struct.pack("<IB", fid, sc) + b"".join(struct.pack("<I", i) for i in (ids or range(sc)))
    p += bytes([mm, 0, 0])
    for s in range(len(E)):
        for j in range(len(E[s])): p += q12(E[s][j])
    return p + tail
def coded_bytes(shifts, residuals, shift_bits=None):       # the syntax of 4.10.2, written by the encoder
    e = Encoder(); ctx = [SeCtx() for _ in range(3)]
    for k in range(3): e.bits(shifts[k], 5)
    for r in residuals:
        for c in range(12): e.se(ctx[param_class(c)], r[c])
    return e.finish()
STEP = lambda sh, c: 1 << sh[param_class(c)]

class Blend(unittest.TestCase):
    def test_param_class(self):
        self.assertEqual([param_class(c) for c in range(12)], [0, 0, 1, 0, 0, 1, 0, 0, 1, 2, 2, 2])
    def test_two_sources_floordiv(self):
        # Endpoint[0][0][c] = 100, Endpoint[0][1][c] = -100: N = -200 * T.
        h = ParamHistory([[[100] * 12, [-100] * 12], [[0] * 12, [0] * 12]])
        self.assertEqual(h.blend(0, 0, 0, 0), 100)
        self.assertEqual(h.blend(0, 0, 1, 0), 99)              # FloorDiv(-200, 65536) = -1, not 0
        self.assertEqual(h.blend(0, 0, 32768, 0), 0)           # -6553600 / 65536 = -100 exactly
        self.assertEqual(h.blend(0, 0, 32769, 0), -1)          # -6553800 / 65536 = -100.003 -> -101
        self.assertEqual(h.blend(0, 0, 65536, 0), -100)
        self.assertEqual(h.blend(0, 0, 1, 65535), 99)          # two sources: T2 takes no part
        h = ParamHistory([[[5] * 12, [8] * 12], [[0] * 12, [0] * 12]])
        self.assertEqual(h.blend(0, 3, 21845, 0), 5)           # 3 * 21845 = 65535 -> 0
        self.assertEqual(h.blend(0, 3, 21846, 0), 6)           # 65538 -> 1
    def test_three_sources(self):
        E = [[[10] * 12, [20] * 12, [-30] * 12]] + [[[0] * 12] * 3] * 2
        h = ParamHistory(E)
        # N = 10 * 16384 + (-40) * 16384 = -491520; -491520 / 65536 = -7.5 -> -8
        self.assertEqual(h.blend(0, 0, 16384, 16384), 2)
        self.assertEqual(h.blend(0, 0, 0, 65536), -30)
        self.assertEqual(h.blend(0, 0, 65536, 0), 20)
        self.assertEqual(h.blend(0, 0, 0, 1), 9)               # FloorDiv(-40, 65536) = -1
    def test_large_coefficients(self):                         # |d| near 2^45, T near 2^16: exact
        a, b = 2 ** 44, -(2 ** 44)
        h = ParamHistory([[[a] * 12, [b] * 12], [[0] * 12] * 2])
        self.assertEqual(h.blend(0, 2, 65535, 0), a + (-(2 ** 45) * 65535) // 65536)
        self.assertEqual(h.blend(0, 2, 65535, 0), -(2 ** 44) + 2 ** 29)   # -2^45 * 65535 / 2^16 = -2^45 + 2^29

class PredictRecord(unittest.TestCase):
    def test_history_0_1_2(self):
        # Source 0: Endpoint[0][0][c] = 100 + c, Endpoint[0][1][c] = -100 + c; source 1: 0 and 65536.
        E = [[[100 + c for c in range(12)], [-100 + c for c in range(12)]], [[0] * 12, [65536] * 12]]
        h = ParamHistory(E)
        self.assertEqual(h.H, 0)
        self.assertEqual(h.predict(0, 4, 1, 0), 103)           # 104 + FloorDiv(-200, 65536): no deviation yet
        self.assertEqual(h.predict(1, 4, 1, 0), 1)
        # Frame 1 at T = 1: projective[0][c] = 110 + c (blend 99 + c: Dev1 = 11), projective[1][c] = c.
        h.record([pset([110 + c for c in range(12)]), pset(list(range(12)))], 1, 0)
        self.assertEqual(h.H, 1)
        self.assertEqual(h.D1[0], [11] * 12)
        self.assertEqual(h.D1[1], [c - 1 for c in range(12)])
        self.assertEqual(h.predict(0, 0, 65536, 0), -100 + 11)  # History 1: blend + Dev1
        self.assertEqual(h.predict(1, 5, 32768, 0), 32768 + 4)
        # Frame 2 at T = 65536: projective[0][c] = 90 (blend -100 + c: Dev1 = 190 - c), projective[1] = 0.
        h.record([pset([90] * 12), pset([0] * 12)], 65536, 0)
        self.assertEqual(h.H, 2)
        self.assertEqual(h.D1[0], [190 - c for c in range(12)]); self.assertEqual(h.D2[0], [11] * 12)
        self.assertEqual(h.D1[1], [-65536] * 12); self.assertEqual(h.D2[1], [c - 1 for c in range(12)])
        # History 2: blend + 2 * Dev1 - Dev2; at T = 32768 the blend of source 0 is c.
        self.assertEqual(h.predict(0, 3, 32768, 0), 3 + 2 * 187 - 11)
        self.assertEqual(h.predict(1, 3, 32768, 0), 32768 - 2 * 65536 - 2)
        # A third record keeps History at 2 and shifts the deviations.
        h.record([pset([0] * 12), pset([0] * 12)], 0, 0)
        self.assertEqual(h.H, 2)
        self.assertEqual(h.D2[0], [190 - c for c in range(12)])
        self.assertEqual(h.D1[0], [-100 - c for c in range(12)])
    def test_fits(self):
        h = ParamHistory([[[0] * 12] * 2] * 2)
        self.assertTrue(h.fits(2)); self.assertFalse(h.fits(3)); self.assertFalse(h.fits(1))
        self.assertFalse(ParamHistory(None).fits(2))

class Endpoints(unittest.TestCase):
    E2 = [[[s * 10 + j] * 12 for j in range(2)] for s in range(2)]
    def test_usable(self):
        self.assertEqual(face_endpoints(face_payload(7, 2, 1, self.E2)), self.E2)
        self.assertEqual(face_endpoints(face_payload(7, 2, 2, self.E2)), self.E2)
        E3 = [[[s * 10 + j] * 12 for j in range(3)] for s in range(3)]
        self.assertEqual(face_endpoints(face_payload(0, 3, 1, E3, tail=b"\xff" * 9)), E3)
        # node ids are not checked here (only when the face is decoded)
        self.assertEqual(face_endpoints(face_payload(0, 2, 1, self.E2, ids=[99999, 5])), self.E2)
    def test_not_usable(self):
        self.assertIsNone(face_endpoints(face_payload(7, 2, 0, [])))
        self.assertIsNone(face_endpoints(face_payload(7, 2, 0, self.E2)))   # motion_model 0: none read
        self.assertIsNone(face_endpoints(face_payload(7, 2, 3, self.E2)))
        self.assertIsNone(face_endpoints(face_payload(7, 4, 1, self.E2)))
        self.assertIsNone(face_endpoints(face_payload(7, 1, 1, self.E2)))
        self.assertIsNone(face_endpoints(face_payload(7, 2, 1, self.E2)[:-1]))    # ends inside them
        self.assertIsNone(face_endpoints(b"\0\0\0\0"))
        self.assertIsNone(face_endpoints(face_payload(7, 2, 1, [])[:12]))         # ends before max_block_log2
        for c, v in ((0, 2 ** 34 + 1), (2, 2 ** 44 + 1), (9, -(2 ** 40) - 1)):
            E = [[list(r) for r in row] for row in self.E2]; E[1][1][c] = v
            self.assertIsNone(face_endpoints(face_payload(7, 2, 1, E)))
        E = [[list(r) for r in row] for row in self.E2]; E[1][1][2] = 2 ** 44; E[0][0][9] = -(2 ** 40)
        self.assertEqual(face_endpoints(face_payload(7, 2, 1, E)), E)           # the bounds are inclusive

class CodedParams(unittest.TestCase):
    E = [[[1000 * c for c in range(12)], [1000 * c + 65536 for c in range(12)]],
         [[-c for c in range(12)], [-c - 3 for c in range(12)]]]
    def test_decode(self):
        h = ParamHistory(self.E); sh = [0, 3, 24]
        res = [[1, -1, 2, 0, 0, 5, 0, 0, -7, 1, 0, -1], [0] * 11 + [-65535]]
        pp = coded_params(coded_bytes(sh, res), 2, h, 32768, 0)
        # History 0: the prediction is the blend, 1000 c + 32768 and -c + FloorDiv(-98304, 65536) = -c - 2.
        self.assertEqual(pp[0], pset([1000 * c + 32768 + res[0][c] * STEP(sh, c) for c in range(12)]))
        self.assertEqual(pp[0][0][:3], [32769, 1000 + 32768 - 1, 2000 + 32768 + 16])
        self.assertEqual(pp[1], pset([-c - 2 for c in range(11)] + [-13 - 65535 * 2 ** 24]))
        # the largest residual, 2^25 - 1, at shift 0 and 2^24 (e: within 2^40 only for small residuals)
        pp = coded_params(coded_bytes([0, 0, 0], [[2 ** 25 - 1] * 12, [-(2 ** 25 - 1)] * 12]), 2, h, 0, 0)
        self.assertEqual(pp[0], pset([1000 * c + 2 ** 25 - 1 for c in range(12)]))
        self.assertEqual(pp[1], pset([-c - 2 ** 25 + 1 for c in range(12)]))
    def test_errors(self):
        h = ParamHistory(self.E)
        def err(data, pc=2):
            with self.assertRaises(Exception) as cm: coded_params(data, pc, h, 0, 0)
            return str(cm.exception)
        self.assertIn("exceeds 2^24", err(coded_bytes([0, 25, 0], [[0] * 12] * 2)))
        self.assertIn("exceeds 2^24", err(coded_bytes([31, 0, 0], [[0] * 12] * 2)))
        self.assertIn("out of range", err(coded_bytes([10, 0, 0], [[2 ** 25 - 1] * 12] * 2)))
        e9 = [0] * 12; e9[9] = -65536                   # source 1: e[0] = -9 - 2^40, beyond 2^40
        self.assertIn("out of range", err(coded_bytes([0, 0, 24], [[0] * 12, e9])))
        e9[9] = 65536                                   # e[0] = 2^40 - 9: within
        self.assertEqual(coded_params(coded_bytes([0, 0, 24], [[0] * 12, e9]), 2, h, 0, 0)[1][1][0], 2 ** 40 - 9)
        big = [0] * 12; big[1] = 2 ** 25 - 1            # m[1] = (2^25 - 1) * 2^10 > 2^34
        self.assertIn("out of range", err(coded_bytes([10, 0, 0], [big, [0] * 12])))
        ok = coded_bytes([1, 2, 3], [[0] * 12] * 2)
        self.assertIn("after its end", err(ok + b"\0"))
        self.assertIn("truncated", err(ok[:4]))
        self.assertIn("truncated", err(b""))
        self.assertIn("corrupt", err(b"\1" + ok[1:]))
        self.assertIn("after its end", err(coded_bytes([1, 2, 3], [[0] * 12] * 2 + [[1000] * 12]), pc=2))  # a third set left over
        self.assertEqual(len(coded_params(ok, 2, h, 0, 0)), 2)
        # the bounds are checked per source, after its 12 coefficients: a second set out of range fails too
        self.assertIn("out of range", err(coded_bytes([10, 0, 0], [[0] * 12, [2 ** 25 - 1] * 12])))

# ---- scan() over hand-made streams ----
def chunk(typ, pay): return struct.pack("<I", len(pay)) + typ + pay + struct.pack("<I", crc32(typ + pay))
def seqh(frames, nodes=1, faces=1):
    return struct.pack("<IIBBBBBIIIIII", 4, 4, 0, 0, 0, 0, 0, 30, 1, frames, nodes, faces, 0)
def fram(fi, ref, t, t2=0, raw=None, coded=None, pc=None, ft=1, byte=None):
    p = struct.pack("<IBIII", fi, ft, ref, t, t2)
    if coded is not None:
        p += bytes([0x80 | (pc if pc is not None else 2) if byte is None else byte]) + struct.pack("<I", len(coded)) + coded
    else:
        raw = raw or []
        p += bytes([len(raw) if byte is None else byte]) + b"".join(q12(v) for v in raw)
    return p + struct.pack("<I", 0)
def stream(chunks, major=2, minor=1, frames=None):
    n = frames if frames is not None else sum(1 for c in chunks if c[0] == b"FRAM")
    d = bytes([0x8A, 77, 77, 86, 13, 10, 26, 10, major, minor, 0, 0]) + chunk(b"SEQH", seqh(n))
    for typ, pay in chunks: d += chunk(typ, pay)
    return d + chunk(b"SEND", struct.pack("<Q", 0))

class Scan(unittest.TestCase):
    E = CodedParams.E
    def face(self, mm=1, sc=2, E=None): return (b"FACE", face_payload(0, sc, mm, self.E if E is None else E))
    def test_raw_then_coded_in_stream_order(self):
        # FRAM chunks in the order frame 2 (raw, T = 21845), frame 0, frame 1 (coded): the history
        # follows the stream order, not frame_index.
        A = [[1000 * c + 21845 + 7 for c in range(12)], [-c - 1 + 2 * c for c in range(12)]]  # Dev1 = 7, 2c
        sh = [0, 2, 4]
        B = coded_bytes(sh, [[1] * 12, [-1] * 12])
        C = coded_bytes([5, 5, 5], [[0] * 12, [0] * 12])
        d = stream([self.face(), (b"FRAM", fram(2, 0, 21845, raw=A)), (b"FRAM", fram(0, 0, 43690, coded=B)),
                    (b"FRAM", fram(1, 0, 65536, coded=C))])
        frames = scan(d)[3]
        self.assertEqual(frames[2][3], [pset(v) for v in A])
        # frame 0, History 1: blend 1000 c + 43690 and -c + FloorDiv(-131070, 65536) = -c - 2
        P0 = [1000 * c + 43690 + 7 + STEP(sh, c) for c in range(12)]
        P1 = [-c - 2 + 2 * c - STEP(sh, c) for c in range(12)]
        self.assertEqual(frames[0][3], [pset(P0), pset(P1)])
        # frame 1, History 2: Dev1 = 7 + step, 2c - step; Dev2 = 7, 2c; blend 1000 c + 65536 and -c - 3
        Q0 = [1000 * c + 65536 + 2 * (7 + STEP(sh, c)) - 7 for c in range(12)]
        Q1 = [-c - 3 + 2 * (2 * c - STEP(sh, c)) - 2 * c for c in range(12)]
        self.assertEqual(frames[1][3], [pset(Q0), pset(Q1)])
        self.assertEqual(frames[1][3][0][0][:3], [65536 + 9, 1000 + 65536 + 9, 2000 + 65536 + 15])
    def test_three_sources_planar(self):
        E3 = [[[100 * s + 10 * j + c for c in range(12)] for j in range(3)] for s in range(3)]
        d = stream([self.face(mm=2, sc=3, E=E3),
                    (b"FRAM", fram(0, 0, 16384, 16384, coded=coded_bytes([0, 0, 0], [[0] * 12] * 3), pc=3))])
        # blend = E0 + FloorDiv(10 * 16384 + 20 * 16384, 65536) = E0 + 7 (7.5 floored)
        self.assertEqual(scan(d)[3][0][3], [pset([100 * s + c + 7 for c in range(12)]) for s in range(3)])
    def test_unfit_raw_frame_is_not_recorded(self):
        # a raw frame with 3 sets on a two-source face does not fit: History stays 0 for the coded one
        bad = [[0] * 12] * 3
        d = stream([self.face(), (b"FRAM", fram(0, 0, 0, raw=bad)),
                    (b"FRAM", fram(1, 0, 0, coded=coded_bytes([0, 0, 0], [[0] * 12] * 2)))])
        self.assertEqual(scan(d)[3][1][3], [pset(self.E[0][0]), pset(self.E[1][0])])
    def test_version_2_0_unchanged(self):
        A = [[1] * 12, [2] * 12]
        d = stream([self.face(mm=0, E=[]), (b"FRAM", fram(0, 0, 0, raw=A))], minor=0)
        self.assertEqual(scan(d)[3][0][3], [pset(v) for v in A])        # no endpoints: not recorded, no error
    def rejected(self, d):
        with self.assertRaises(Exception): scan(d)
    def test_rejections(self):
        ok = coded_bytes([0, 0, 0], [[0] * 12] * 2)
        self.assertEqual(len(scan(stream([self.face(), (b"FRAM", fram(0, 0, 0, coded=ok))]))[3][0][3]), 2)
        self.rejected(stream([self.face(), (b"FRAM", fram(0, 0, 0, coded=ok))], major=1))  # needs version 2
        self.rejected(stream([self.face(), (b"FRAM", fram(0, 0, 0, coded=ok, pc=0))]))     # count 0
        self.rejected(stream([self.face(), (b"FRAM", fram(0, 0, 0, coded=ok, pc=4))]))     # count > 3
        self.rejected(stream([self.face(), (b"FRAM", fram(0, 0, 0, coded=ok, pc=3))]))     # 3 != source_count
        self.rejected(stream([self.face(), (b"FRAM", fram(0, 0, 0, coded=ok, pc=1))]))
        self.rejected(stream([self.face(mm=0, E=[]), (b"FRAM", fram(0, 0, 0, coded=ok))]))  # no endpoints
        self.rejected(stream([self.face(), (b"FRAM", fram(0, 0, 0, coded=ok + b"\0"))]))   # bytes after the end
        self.rejected(stream([self.face(), (b"FRAM", fram(0, 0, 0, coded=ok[:-1]))]))      # truncated
        self.rejected(stream([self.face(), (b"FRAM", fram(0, 0, 0, coded=ok, ft=0))]))     # a node frame
        self.rejected(stream([self.face(), (b"FRAM", fram(0, 0, 0, raw=[[0] * 12] * 2, byte=0x82))]))  # bit 7, raw data
        p = fram(0, 0, 0, coded=ok); self.rejected(stream([self.face(), (b"FRAM", p + b"\0")]))      # payload size
        self.rejected(stream([self.face(), (b"FRAM", p[:-1])]))

if __name__ == "__main__":
    unittest.main()

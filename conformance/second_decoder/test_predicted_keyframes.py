# The second decoder's predicted keyframes of version 2.2 (spec.md 5.6.3): parse_predicted(),
# predict_keyframe(), add_residual() and Keyframes.decode_at() over small hand-made streams
# (lossless keyframes and residuals written by a test-only encoder of 5.6.1, geometries by the
# test-only arithmetic encoder of test_mmdec_arith.py): the prediction (a copy without blocks,
# identity and shifted planar blocks, the hole fill also with alpha), both residual rules, every
# check of decode_predicted() in its order, and the depth limit with and without a warm cache.
# Run: python3 -m pytest conformance/second_decoder/test_predicted_keyframes.py
import ctypes, hashlib, os, struct, subprocess, sys, tempfile, unittest
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mmdec_spec import (Z, scan, crc32, med, decode_geometry, parse_predicted, predict_keyframe,
                        add_residual, Keyframes, PREDICTED_HEADER_SIZE, MAX_PREDICTION_DEPTH)
from mmdec_arith import Ctx, SeCtx
from test_mmdec_arith import Encoder

W = H = 4
ONE = 1 << 28
IDENTITY = ([ONE, 0, 0, 0, ONE, 0, 0, 0, ONE], [0, 0, 0])
def shifted(px): return ([ONE, 0, px * ONE, 0, ONE, 0, 0, 0, ONE], [0, 0, 0])   # x' = x + px pixels

# ---- test-only encoders ----
Z.ZSTD_compressBound.restype = ctypes.c_size_t
Z.ZSTD_compress.restype = ctypes.c_size_t
def zstd(b):
    cap = Z.ZSTD_compressBound(len(b)); out = ctypes.create_string_buffer(cap)
    n = Z.ZSTD_compress(out, cap, bytes(b), len(b), 3)
    assert not Z.ZSTD_isError(n)
    return out.raw[:n]
def lossless(img, w=W, h=H):            # 5.6.1 / 11.2: colour transform, MED residuals, one zstd frame
    planes = [bytearray(p[1] for p in img), bytearray((p[0] - p[1]) & 255 for p in img),
              bytearray((p[2] - p[1]) & 255 for p in img)]
    res = bytearray()
    for P in planes:
        res += bytes((P[j * w + i] - med(P, w, i, j)) & 255 for j in range(h) for i in range(w))
    return zstd(res)
def geometry(blocks, node_id, mbl=2):   # 4x4, one root: [] (an absent leaf) or [disparity] (one block)
    e = Encoder()
    e.bit(Ctx(), 0)                                    # split_flag, SplitCtx[1][0]
    e.bit(Ctx(), 1 if blocks else 0)                   # present_flag, PresentCtx[0]
    if blocks:
        e.se(SeCtx(), blocks[0])                       # disparity_residual, class 0, precision_shift 0
        e.se(SeCtx(), 0); e.se(SeCtx(), 0)             # gradients (log2 2 >= GRADIENT_MIN_LOG2)
    return struct.pack("<IBBI", node_id, mbl, 0, len(blocks)) + e.finish()
def predicted(ref, P=IDENTITY, rc=0, residual=b""):
    m, e = P
    return struct.pack("<I9q3qB", ref, *m, *e, rc) + residual
def node(node_id, codec, payload, mask=None):
    p = struct.pack("<II", node_id, 0) + bytes(128) + struct.pack("<iiBI", -1, -1, codec, len(payload)) + payload
    if mask is not None: p += struct.pack("<I", len(mask)) + mask
    return p
def alpha_mask(bits):                    # bits[y][x] -> the zstd frame of 5.8.1
    return zstd(bytes(sum(b << (7 - x) for x, b in enumerate(row)) for row in bits))
def chunk(typ, pay): return struct.pack("<I", len(pay)) + typ + pay + struct.pack("<I", crc32(typ + pay))
def node_frame(fi, ref): return struct.pack("<IBIIIBI", fi, 0, ref, 0, 0, 0, 0)
def stream(chunks, nodes, major=2, minor=2, alpha=0):
    frames = sum(1 for c in chunks if c[0] == b"FRAM")
    d = bytes([0x8A, 77, 77, 86, 13, 10, 26, 10, major, minor, 0, 0])
    d += chunk(b"SEQH", struct.pack("<IIBBBBBIIIIII", W, H, 0, 1, 13, 0, 1, 30, 1, frames, nodes, 0, alpha))
    for typ, pay in chunks: d += chunk(typ, pay)
    return d + chunk(b"SEND", struct.pack("<Q", 0))
def keyframes(d):
    hdr, nodes, faces, frames, patches = scan(d)
    return Keyframes(hdr, nodes)

REF = [(16 * x + 3 * y, 40 * y + x, 255 - 17 * x - y) for y in range(H) for x in range(W)]
ZERO = [(0, 0, 0)] * (W * H)
def px(img, x, y): return img[y * W + x]

def two_nodes(pred_payload, geom=None, chunks_after=(), **kw):
    """Node 0 intra (REF) with its GEOM, node 1 predicted from it."""
    return stream([(b"NODE", node(0, 0, lossless(REF))), (b"GEOM", geom or geometry([100], 0)),
                   (b"NODE", node(1, 2, pred_payload)), *chunks_after], 2, **kw)

class Parse(unittest.TestCase):
    def test_fields(self):
        P = ([1, -2, 3, -4, 5, -6, 7, -8, 9], [-(1 << 40), 0, 1 << 40])
        ref, Q, rc, res = parse_predicted(predicted(7, P, 1, b"xyz"))
        self.assertEqual((ref, Q, rc, res), (7, P, 1, b"xyz"))
        self.assertEqual(len(predicted(0)), PREDICTED_HEADER_SIZE)
    def test_truncated(self):
        with self.assertRaisesRegex(Exception, "payload is truncated"): parse_predicted(predicted(0)[:100])

class Prediction(unittest.TestCase):
    def test_no_blocks_copies_the_reference(self):
        self.assertEqual(predict_keyframe(REF, [], shifted(3), W, H), REF)
    def test_identity_block_reproduces_the_reference(self):
        # bilinear at every pixel centre (Fx = Fy = 0) gives the pixel itself
        blocks = decode_geometry(geometry([100], 0), W, H)
        self.assertEqual(blocks, [(0, 0, 2, 100, 0, 0)])
        self.assertEqual(predict_keyframe(REF, blocks, IDENTITY, W, H), REF)
    def test_shift_leaves_a_hole_that_is_filled(self):
        # one pixel to the right: column 0 is uncovered, filled from its only candidate (right, distance 1)
        out = predict_keyframe(REF, decode_geometry(geometry([100], 0), W, H), shifted(1), W, H)
        for y in range(H):
            for x in range(W): self.assertEqual(px(out, x, y), px(REF, max(x - 1, 0), y))
    def test_block_outside_the_frame_gives_black(self):
        # every pixel uncovered (Holes == N): nothing to fill from, the prediction stays black
        out = predict_keyframe(REF, decode_geometry(geometry([100], 0), W, H), shifted(8), W, H)
        self.assertEqual(out, ZERO)

class Residual(unittest.TestCase):
    def test_codec_0_mod_256(self):
        self.assertEqual(add_residual([(250, 0, 7)], [(10, 255, 0)], 0), [(4, 255, 7)])
    def test_codec_1_offset_and_clip(self):
        self.assertEqual(add_residual([(250, 0, 7), (100, 100, 100)], [(200, 10, 128), (128, 129, 127)], 1),
                         [(255, 0, 7), (100, 101, 99)])

class Decode(unittest.TestCase):
    def test_residual_on_the_prediction(self):
        D = [((7 * i) & 255, (200 + i) & 255, 255 - i) for i in range(W * H)]
        K = keyframes(two_nodes(predicted(0, shifted(1), 0, lossless(D)),
                                chunks_after=[(b"FRAM", node_frame(0, 1))]))
        img = K.rgb(1)
        for y in range(H):
            for x in range(W):
                p = px(REF, max(x - 1, 0), y); dd = D[y * W + x]
                self.assertEqual(px(img, x, y), tuple((p[c] + dd[c]) & 255 for c in range(3)))
        self.assertEqual(K.decode_at(1, 0)[1], 1)                  # depth 1, cached
    def test_alpha_stream_fills_and_keeps_its_own_mask(self):
        # with alpha the prediction is still hole-filled; the mask is the node's own, not the reference's
        full = alpha_mask([[1] * W] * H); part = alpha_mask([[1, 0, 0, 1]] * H)
        d = stream([(b"NODE", node(0, 0, lossless(REF), full)), (b"GEOM", geometry([100], 0)),
                    (b"NODE", node(1, 2, predicted(0, shifted(1), 0, lossless(ZERO)), part)),
                    (b"FRAM", node_frame(0, 1))], 2, alpha=1)
        K = keyframes(d)
        self.assertEqual(K.rgb(1), [px(REF, max(x - 1, 0), y) for y in range(H) for x in range(W)])
        self.assertEqual(K.mask(1), [255, 0, 0, 255] * H)
    def test_cli_node_frame(self):
        d = two_nodes(predicted(0, IDENTITY, 0, lossless(ZERO)), chunks_after=[(b"FRAM", node_frame(0, 1))])
        with tempfile.NamedTemporaryFile(suffix=".mmv") as f:
            f.write(d); f.flush()
            out = subprocess.run([sys.executable, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                  "mmdec_spec.py"), f.name], capture_output=True, check=True).stdout
        self.assertEqual(out, (hashlib.md5(bytes(v for p in REF for v in p)).hexdigest() + "  0\n").encode())

class Checks(unittest.TestCase):
    def fails(self, d, msg, node_id=1):
        with self.assertRaisesRegex(Exception, msg): keyframes(d).rgb(node_id)
    def test_each_check(self):
        good = lossless(ZERO)
        self.fails(two_nodes(predicted(0)[:100]), "payload is truncated")
        big = ([1 << 34, 0, 0, 0, 1 << 34, 0, 0, 0, (1 << 44) + 1], [0, 0, 0])
        self.fails(two_nodes(predicted(0, big, 0, good)), "reference params out of range")
        self.fails(two_nodes(predicted(0, ([ONE] * 9, [0, (1 << 40) + 1, 0]), 0, good)), "reference params out of range")
        self.fails(two_nodes(predicted(0, IDENTITY, 2, good)), "unknown residual codec 2")
        self.fails(two_nodes(predicted(5, IDENTITY, 0, good)), "reference node 5 does not exist")
        self.fails(two_nodes(predicted(1, IDENTITY, 0, good)), "a node cannot reference itself")
        self.fails(two_nodes(predicted(0, IDENTITY, 0, b"")), "residual: ")         # empty residual
        self.fails(two_nodes(predicted(0, IDENTITY, 0, good[:-1])), "residual: ")
    def test_the_order_of_the_checks(self):
        # a truncated payload is reported before the parameters; the parameters before the residual codec;
        # the residual codec before the version; the version before the reference
        big = ([0] * 9, [1 << 41, 0, 0])
        self.fails(two_nodes(predicted(9, big, 7, b"")), "reference params out of range")
        self.fails(two_nodes(predicted(9, IDENTITY, 7, b"")), "unknown residual codec 7")
        v1 = stream([(b"NODE", node(0, 0, lossless(REF))), (b"NODE", node(1, 2, predicted(9)))], 2, major=1, minor=2)
        self.fails(v1, "needs a version 2 stream")
    def test_reference_must_precede(self):
        good = lossless(ZERO)
        # the reference's NODE after this one (its GEOM after it too)
        d = stream([(b"NODE", node(1, 2, predicted(0, IDENTITY, 0, good))), (b"NODE", node(0, 0, lossless(REF))),
                    (b"GEOM", geometry([100], 0))], 2)
        self.fails(d, "reference node 0 does not precede it")
        # an absent reference
        d = stream([(b"NODE", node(1, 2, predicted(0, IDENTITY, 0, good)))], 2)
        self.fails(d, "reference node 0 does not precede it")
        # the reference's GEOM absent, or after this NODE
        d = stream([(b"NODE", node(0, 0, lossless(REF))), (b"NODE", node(1, 2, predicted(0, IDENTITY, 0, good)))], 2)
        self.fails(d, r"reference node 0 has no earlier geometry \(GEOM\)")
        d = stream([(b"NODE", node(0, 0, lossless(REF))), (b"NODE", node(1, 2, predicted(0, IDENTITY, 0, good))),
                    (b"GEOM", geometry([100], 0))], 2)
        self.fails(d, r"reference node 0 has no earlier geometry \(GEOM\)")
        # a GEOM of this node (not of the reference) does not count
        d = stream([(b"NODE", node(0, 0, lossless(REF))), (b"NODE", node(1, 2, predicted(0, IDENTITY, 0, good))),
                    (b"GEOM", geometry([], 1))], 2)
        self.fails(d, r"has no earlier geometry")
    def test_errors_of_the_reference(self):
        good = lossless(ZERO)
        # the reference's keyframe is broken: an error of this keyframe too, before its residual
        d = stream([(b"NODE", node(0, 0, lossless(REF)[:-1])), (b"GEOM", geometry([100], 0)),
                    (b"NODE", node(1, 2, predicted(0, IDENTITY, 0, b"")))], 2)
        self.fails(d, "NODE #0")
        # the reference's geometry is broken (block_count 2 for a 4x4 node of one block)
        g = bytearray(geometry([100], 0)); g[6] = 2
        d = stream([(b"NODE", node(0, 0, lossless(REF))), (b"GEOM", bytes(g)),
                    (b"NODE", node(1, 2, predicted(0, IDENTITY, 0, good)))], 2)
        self.fails(d, "GEOM")

def chain(n):
    """Node 0 intra, nodes 1 .. n each predicted from the one before (geometries without blocks)."""
    res = lossless([(1, 2, 3)] * (W * H)); ch = [(b"NODE", node(0, 0, lossless(REF))), (b"GEOM", geometry([], 0))]
    for k in range(1, n + 1):
        ch += [(b"NODE", node(k, 2, predicted(k - 1, IDENTITY, 0, res))), (b"GEOM", geometry([], k))]
    return stream(ch, n + 1)

class Depth(unittest.TestCase):
    def test_64_predicted_keyframes_decode(self):
        K = keyframes(chain(MAX_PREDICTION_DEPTH))
        img, d = K.decode_at(MAX_PREDICTION_DEPTH, 0)
        self.assertEqual(d, MAX_PREDICTION_DEPTH)
        self.assertEqual(img, [tuple((v + MAX_PREDICTION_DEPTH * (c + 1)) & 255 for c, v in enumerate(p)) for p in REF])
    def test_65_fail(self):
        n = MAX_PREDICTION_DEPTH + 1
        with self.assertRaisesRegex(Exception, "NODE #1 at offset [0-9]+: predicted keyframe: more than 64 predicted "
                                    "keyframes in a chain"): keyframes(chain(n)).rgb(n)
    def test_65_fail_with_a_warm_cache(self):
        # caching never changes a result: node 64 (depth 64) decodes and is cached, node 65 still fails
        n = MAX_PREDICTION_DEPTH + 1
        K = keyframes(chain(n))
        for k in range(n): K.rgb(k)                  # every cached one decodes
        with self.assertRaisesRegex(Exception, "more than 64 predicted keyframes"): K.rgb(n)
        K = keyframes(chain(n)); K.rgb(MAX_PREDICTION_DEPTH)
        # the same node is named as uncached: node 1, reached at Depth 64 from node 65
        with self.assertRaisesRegex(Exception, "NODE #1 at offset [0-9]+: predicted keyframe: more than 64"): K.rgb(n)
        self.assertEqual(K.decode_at(MAX_PREDICTION_DEPTH, 0)[1], MAX_PREDICTION_DEPTH)   # still fine

if __name__ == "__main__":
    unittest.main()

# The second decoder's frame residuals of version 2.2 (spec.md 3.3, 3.7, 3.7.2, 3.9, 5, 5.8, 5.9):
# scan() of RESD chunks and of hole_patch_count's two bits (every check and reference message, in
# the order 3.7 and 3.9 give), add_frame_residual() over small hand-made streams (lossless residuals
# written by the test-only encoder of test_predicted_keyframes.py; an AV1 residual taken from the
# conformance stream odd_3x5, whose keyframes are 3x5 AV1 pictures): a region not at the origin,
# sums wrapping mod 256 (codec 0) and clamped (codec 1), the residual after the hole patch, alpha
# (colour only, RGB 0 where alpha is 0), every decoding check in its order, and the command line.
# Run: python3 conformance/second_decoder/test_frame_residuals.py
import hashlib, os, struct, subprocess, sys, tempfile, unittest
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from mmdec_spec import (scan, crc32, parse_node, decode_keyframe, decode_frames, add_frame_residual, md5,
                        RESIDUAL_HEADER_SIZE)
from test_predicted_keyframes import lossless, geometry, alpha_mask, node, chunk, zstd

W, H = 8, 6
ONE = 1 << 28
IDENTITY = ([ONE, 0, 0, 0, ONE, 0, 0, 0, ONE], [0, 0, 0])

# ---- test-only stream writer ----
def proj(P): return struct.pack("<9q3q", *P[0], *P[1])
def planar_face(fid=0, ids=(0, 1)):     # a planar face; its nodes' geometries have no blocks: a copy of node ids[0]
    return struct.pack("<IB", fid, len(ids)) + b"".join(struct.pack("<I", i) for i in ids) + bytes([2, 0, 0]) + \
        proj(IDENTITY) * (len(ids) * len(ids))
def node_frame(fi, ref, hp=0): return struct.pack("<IBIIIBI", fi, 0, ref, 0, 0, 0, hp)
def face_frame(fi, ref=0, t=32768, hp=2): return struct.pack("<IBIIIBI", fi, 1, ref, t, 0, 0, hp)
def resd(fi, x, y, w, h, rc=0, payload=b""): return struct.pack("<IIIIIB", fi, x, y, w, h, rc) + payload
def ptch_whole(fi, img):                # one 8-pixel tile (tile_log2 3) covering the 8x6 frame; lossless mosaic
    mosaic = [img[y * W + x] if y < H else (0, 0, 0) for y in range(8) for x in range(8)]
    pay = lossless(mosaic, 8, 8)
    return struct.pack("<IBIB", fi, 3, 1, 0) + struct.pack("<BI", 0, len(pay)) + pay
RECORDS = (b"NODE", b"GEOM", b"FACE", b"FRAM", b"PTCH", b"RESD")
def build(chunks, nodes=2, faces=1, major=2, minor=2, alpha=0, index=False, skip_in_index=()):
    """The stream and the offset of each chunk of `chunks` (3.2)."""
    frames = sum(1 for c in chunks if c[0] == b"FRAM")
    d = bytes([0x8A, 77, 77, 86, 13, 10, 26, 10, major, minor, 0, 0])
    d += chunk(b"SEQH", struct.pack("<IIBBBBBIIIIII", W, H, 0, 1, 13, 0, 1, 30, 1, frames, nodes, faces, alpha))
    offs = []
    for typ, pay in chunks: offs.append(len(d)); d += chunk(typ, pay)
    end = 0
    if index:
        ent = [(typ, struct.unpack_from("<I", pay)[0], o) for (typ, pay), o in zip(chunks, offs)
               if typ in RECORDS and o not in skip_in_index]
        end = len(d)
        d += chunk(b"INDX", struct.pack("<I", len(ent)) + b"".join(t + struct.pack("<IQ", i, o) for t, i, o in ent))
    return d + chunk(b"SEND", struct.pack("<Q", end)), offs

A_IMG = [(30 * x + 7, 40 * y + 3 * x, 255 - 20 * x - 9 * y) for y in range(H) for x in range(W)]
B_IMG = [(200, 100, 50)] * (W * H)
def px(img, x, y): return img[y * W + x]
def base(*extra, alpha=0, masks=(None, None), **kw):
    """Node 0 (A_IMG) and node 1 (B_IMG) with geometries without blocks, face 0 = planar (0, 1):
    a face frame is a copy of node 0. Frame 0 is node 0; `extra` adds chunks (more frames)."""
    ch = [(b"NODE", node(0, 0, lossless(A_IMG, W, H), masks[0])), (b"GEOM", geometry([], 0, 3)),
          (b"NODE", node(1, 0, lossless(B_IMG, W, H), masks[1])), (b"GEOM", geometry([], 1, 3)),
          (b"FACE", planar_face()), (b"FRAM", node_frame(0, 0)), *extra]
    return build(ch, alpha=alpha, **kw)
def pictures(d): return [(img, A) for _, img, A in decode_frames(d)]
def added(P, D, rc):
    return tuple((p + q) & 255 if rc == 0 else min(max(p + q - 128, 0), 255) for p, q in zip(P, D))

class Decode(unittest.TestCase):
    def check_region(self, out, before, D, x0, y0, w, h, rc):
        for y in range(H):
            for x in range(W):
                if x0 <= x < x0 + w and y0 <= y < y0 + h:
                    self.assertEqual(px(out, x, y), added(px(before, x, y), D[(y - y0) * w + x - x0], rc), (x, y))
                else: self.assertEqual(px(out, x, y), px(before, x, y), (x, y))   # outside the region: unchanged
    def test_codec_0_region_not_at_the_origin_wraps_mod_256(self):
        w, h = 4, 3
        D = [(200 + 13 * i & 255, 255 - i, 128 + 9 * i & 255) for i in range(w * h)]
        d, _ = base((b"RESD", resd(1, 3, 2, w, h, 0, lossless(D, w, h))), (b"FRAM", face_frame(1)))
        pics = pictures(d)
        self.assertEqual(pics[0][0], A_IMG)                     # the node frame
        self.check_region(pics[1][0], A_IMG, D, 3, 2, w, h, 0)
        wrapped = sum(1 for j in range(h) for i in range(w) for c in range(3)
                      if px(A_IMG, 3 + i, 2 + j)[c] + D[j * w + i][c] > 255)
        self.assertGreater(wrapped, 0)                          # some sums do wrap past 255
        self.assertLess(wrapped, 3 * w * h)                     # and some do not
    def test_codec_0_whole_frame_and_1x1_corner(self):
        D = [(255, 1, 128)] * (W * H)
        d, _ = base((b"RESD", resd(1, 0, 0, W, H, 0, lossless(D, W, H))), (b"FRAM", face_frame(1)),
                    (b"RESD", resd(2, W - 1, H - 1, 1, 1, 0, lossless([(1, 2, 3)], 1, 1))), (b"FRAM", face_frame(2)))
        pics = pictures(d)
        self.check_region(pics[1][0], A_IMG, D, 0, 0, W, H, 0)
        self.check_region(pics[2][0], A_IMG, [(1, 2, 3)], W - 1, H - 1, 1, 1, 0)   # its own residual only
    def test_face_frame_without_residual_is_untouched(self):
        D = [(9, 9, 9)] * 4
        d, _ = base((b"RESD", resd(2, 0, 0, 2, 2, 0, lossless(D, 2, 2))), (b"FRAM", face_frame(1, hp=0)),
                    (b"FRAM", face_frame(2)))
        pics = pictures(d)
        self.assertEqual(pics[1][0], A_IMG)
        self.check_region(pics[2][0], A_IMG, D, 0, 0, 2, 2, 0)
    def test_after_the_hole_patch(self):
        # hole_patch_count 3: the patch replaces the picture, then the residual is added to the patched pixels
        M = [(x * 31 & 255, y * 50, 77) for y in range(H) for x in range(W)]
        D = [(250, 6, 129)] * 6
        d, _ = base((b"PTCH", ptch_whole(1, M)), (b"RESD", resd(1, 5, 3, 3, 2, 0, lossless(D, 3, 2))),
                    (b"FRAM", face_frame(1, hp=3)), (b"PTCH", ptch_whole(2, M)), (b"FRAM", face_frame(2, hp=1)))
        pics = pictures(d)
        self.assertEqual(pics[2][0], M)                        # the patch alone
        self.check_region(pics[1][0], M, D, 5, 3, 3, 2, 0)
    def test_resd_may_come_anywhere_before_its_frame(self):
        # before the NODE and FACE chunks, and before a PTCH of its frame
        D = [(1, 1, 1)] * 2
        ch = [(b"RESD", resd(0, 1, 1, 2, 1, 0, lossless(D, 2, 1))),
              (b"NODE", node(0, 0, lossless(A_IMG, W, H))), (b"GEOM", geometry([], 0, 3)),
              (b"NODE", node(1, 0, lossless(B_IMG, W, H))), (b"GEOM", geometry([], 1, 3)),
              (b"FACE", planar_face()), (b"FRAM", face_frame(0))]
        d, _ = build(ch, index=True)
        self.check_region(pictures(d)[0][0], A_IMG, D, 1, 1, 2, 1, 0)
    @unittest.skipUnless(os.path.exists(os.path.join(HERE, "..", "streams", "odd_3x5.mmv")), "no odd_3x5 stream")
    def test_codec_1_clamped(self):
        # an AV1 picture of 3x5 (node 0 of odd_3x5) as the residual of the region (4, 1) .. (6, 5);
        # the picture under it is 0 or 255, so D - 128 clamps at both ends (and some sums are inside)
        with open(os.path.join(HERE, "..", "streams", "odd_3x5.mmv"), "rb") as f: src = f.read()
        codec, av1, _ = parse_node(scan(src)[1][0])
        self.assertEqual(codec, 1)
        D = decode_keyframe(1, av1, 3, 5)
        IMG = [(0, 255, 100) if (x + y) & 1 else (255, 0, 140) for y in range(H) for x in range(W)]
        ch = [(b"NODE", node(0, 0, lossless(IMG, W, H))), (b"GEOM", geometry([], 0, 3)),
              (b"NODE", node(1, 0, lossless(B_IMG, W, H))), (b"GEOM", geometry([], 1, 3)),
              (b"FACE", planar_face()), (b"RESD", resd(0, 4, 1, 3, 5, 1, av1)), (b"FRAM", face_frame(0))]
        out = pictures(build(ch)[0])[0][0]
        self.check_region(out, IMG, D, 4, 1, 3, 5, 1)
        sums = [px(IMG, 4 + i, 1 + j)[c] + D[j * 3 + i][c] - 128 for j in range(5) for i in range(3) for c in range(3)]
        self.assertTrue(any(v < 0 for v in sums) and any(v > 255 for v in sums) and any(0 <= v <= 255 for v in sums))
    def test_alpha_changes_colour_only(self):
        # face frames copy node 0 with its mask: the residual adds colour everywhere in its region, the alpha plane
        # stays the mask, and the output has RGB 0 where alpha is 0 whatever the residual added (5.8)
        bits = [[1, 1, 0, 0, 1, 1, 0, 0]] * H
        mask = [255 if bits[y][x] else 0 for y in range(H) for x in range(W)]
        D = [(5, 6, 7)] * 8
        d, _ = base((b"RESD", resd(1, 2, 2, 4, 2, 0, lossless(D, 4, 2))), (b"FRAM", face_frame(1)),
                    alpha=1, masks=(alpha_mask(bits), alpha_mask([[1] * W] * H)))
        (img0, A0), (img1, A1) = pictures(d)
        self.assertEqual((A0, A1), (mask, mask))
        self.check_region(img1, A_IMG, D, 2, 2, 4, 2, 0)
        out = bytes(v for p, a in zip(img1, A1) for v in ((*p, a) if a else (0, 0, 0, 0)))
        self.assertEqual(md5(img1, A1), hashlib.md5(out).hexdigest())
        self.assertEqual(out[4 * (2 * W + 2):4 * (2 * W + 4)], bytes(8))          # (2, 2), (3, 2): alpha 0, black
        self.assertEqual(out[4 * (2 * W + 4):4 * (2 * W + 4) + 4], bytes([*added(px(A_IMG, 4, 2), D[2], 0), 255]))
    def test_the_residual_is_listed_in_the_index(self):
        r = (b"RESD", resd(1, 0, 0, 1, 1, 0, lossless([(0, 0, 0)], 1, 1)))
        d, offs = base(r, (b"FRAM", face_frame(1)), index=True)
        self.assertEqual(len(pictures(d)), 2)
        d, _ = base(r, (b"FRAM", face_frame(1)), index=True, skip_in_index=(offs[6],))
        with self.assertRaises(Exception): scan(d)               # an INDX without the RESD does not list every record

class ScanChecks(unittest.TestCase):
    """3.9 (the RESD chunk) and 3.7 (hole_patch_count): errors at open, with the reference messages."""
    def fails(self, chunks_offs, msg):
        d, offs = chunks_offs
        with self.assertRaises(Exception) as cm: scan(d)
        self.assertEqual(str(cm.exception), msg.format(*offs))
    R1 = (b"RESD", resd(1, 0, 0, 1, 1, 0, lossless([(0, 0, 0)], 1, 1)))
    def test_version_1(self):
        d = build([(b"NODE", node(0, 0, lossless(A_IMG, W, H))), (b"RESD", resd(0, 0, 0, 1, 1)),
                   (b"FRAM", node_frame(0, 0))], major=1, minor=2)
        self.fails(d, "RESD chunk at offset {1}: a frame residual needs a version 2 stream")
        # the version is checked first: before the frame_index and before the payload's length
        d = build([(b"NODE", node(0, 0, lossless(A_IMG, W, H))), (b"RESD", resd(7, 0, 0, 1, 1)),
                   (b"FRAM", node_frame(0, 0))], major=1, minor=2)
        self.fails(d, "RESD chunk at offset {1}: a frame residual needs a version 2 stream")
        d = build([(b"NODE", node(0, 0, lossless(A_IMG, W, H))), (b"RESD", b"\0"), (b"FRAM", node_frame(0, 0))],
                  major=1, minor=2)
        self.fails(d, "RESD chunk at offset {1}: a frame residual needs a version 2 stream")
    def test_frame_index_outside(self):
        self.fails(base((b"RESD", resd(2, 0, 0, 1, 1)), (b"FRAM", face_frame(1, hp=0))),
                   "RESD chunk at offset {6}: frame_index 2 is outside the header's count")
        self.fails(base((b"RESD", resd(0xFFFFFFFF, 0, 0, 1, 1)), (b"FRAM", face_frame(1, hp=0))),
                   "RESD chunk at offset {6}: frame_index 4294967295 is outside the header's count")
    def test_shorter_than_a_frame_index(self):
        # 3.9: "error if chunk_size < 4"; reported like a GEOM's (3.9's table: N = 0 when the payload is shorter)
        for pay in (b"", b"\1\0\0"):
            self.fails(base((b"RESD", pay), (b"FRAM", face_frame(1, hp=0))),
                       "RESD chunk at offset {6}: frame_index 0 is outside the header's count")
    def test_after_its_frame(self):
        self.fails(base((b"FRAM", face_frame(1, hp=0)), self.R1),
                   "RESD chunk at offset {7}: comes after the record of frame 1")
        # the record of a node frame too (frame 0 of base())
        self.fails(base((b"RESD", resd(0, 0, 0, 1, 1)), (b"FRAM", face_frame(1, hp=0))),
                   "RESD chunk at offset {6}: comes after the record of frame 0")
    def test_two_for_one_frame(self):
        self.fails(base(self.R1, self.R1, (b"FRAM", face_frame(1))), "RESD chunk at offset {7}: frame 1 has two")
        # the order check comes before the duplicate check
        self.fails(base(self.R1, (b"FRAM", face_frame(1)), self.R1),
                   "RESD chunk at offset {8}: comes after the record of frame 1")
    def test_hole_patch_count_at_most_3(self):
        for hp in (4, 6, 0x80000002):
            self.fails(base(self.R1, (b"FRAM", face_frame(1, hp=hp))),
                       "FRAM chunk at offset {7} (frame 1): hole_patch_count must be at most 3")
    def test_bit_1_without_resd(self):
        self.fails(base((b"FRAM", face_frame(1, hp=2))),
                   "FRAM chunk at offset {6} (frame 1): hole_patch_count has bit 1 set but no RESD precedes it")
        # a RESD of another frame does not count
        self.fails(base((b"RESD", resd(2, 0, 0, 1, 1)), (b"FRAM", face_frame(1, hp=2)), (b"FRAM", face_frame(2))),
                   "FRAM chunk at offset {7} (frame 1): hole_patch_count has bit 1 set but no RESD precedes it")
    def test_resd_without_bit_1(self):
        self.fails(base(self.R1, (b"FRAM", face_frame(1, hp=0))),
                   "FRAM chunk at offset {7} (frame 1): a RESD precedes it but bit 1 of hole_patch_count is 0")
        self.fails(base((b"PTCH", ptch_whole(1, A_IMG)), self.R1, (b"FRAM", face_frame(1, hp=1))),
                   "FRAM chunk at offset {8} (frame 1): a RESD precedes it but bit 1 of hole_patch_count is 0")
    def test_patch_bit_is_checked_before_the_residual_bit(self):
        # hole_patch_count 3 with a RESD but no PTCH: the PTCH rule fails first (its message says "is 1")
        self.fails(base(self.R1, (b"FRAM", face_frame(1, hp=3))),
                   "FRAM chunk at offset {7} (frame 1): hole_patch_count is 1 but no PTCH precedes it")
        # hole_patch_count 2 with a PTCH and a RESD: the PTCH rule ("... is 0") fails first
        self.fails(base((b"PTCH", ptch_whole(1, A_IMG)), self.R1, (b"FRAM", face_frame(1, hp=2))),
                   "FRAM chunk at offset {8} (frame 1): a PTCH precedes it but hole_patch_count is 0")
        # both missing: the PTCH rule too
        self.fails(base((b"FRAM", face_frame(1, hp=3))),
                   "FRAM chunk at offset {6} (frame 1): hole_patch_count is 1 but no PTCH precedes it")
    def test_node_frame(self):
        self.fails(base((b"RESD", resd(1, 0, 0, 1, 1)), (b"FRAM", node_frame(1, 0, hp=2))),
                   "FRAM chunk at offset {7} (frame 1): a node frame has no residual")
        # patch and residual: the patch is named first
        self.fails(base((b"PTCH", ptch_whole(1, A_IMG)), (b"RESD", resd(1, 0, 0, 1, 1)),
                        (b"FRAM", node_frame(1, 0, hp=3))), "FRAM chunk at offset {8} (frame 1): a node frame has no hole patch")
        # the residual rules come after frame_type and the count's range, before the named node
        self.fails(base((b"RESD", resd(1, 0, 0, 1, 1)), (b"FRAM", node_frame(1, 9, hp=2))),
                   "FRAM chunk at offset {7} (frame 1): a node frame has no residual")
        self.fails(base((b"FRAM", node_frame(1, 9, hp=2))),
                   "FRAM chunk at offset {6} (frame 1): hole_patch_count has bit 1 set but no RESD precedes it")
    def test_order_against_the_earlier_checks(self):
        fr = bytearray(face_frame(1, hp=2)); fr[4] = 2                 # frame_type 2 and no RESD
        self.fails(base((b"FRAM", bytes(fr))), "FRAM chunk at offset {6} (frame 1): unknown frame_type 2")
        fr = bytearray(face_frame(1, hp=5)); fr[4] = 2                 # frame_type before hole_patch_count's range
        self.fails(base((b"FRAM", bytes(fr))), "FRAM chunk at offset {6} (frame 1): unknown frame_type 2")
        self.fails(base((b"FRAM", face_frame(1, ref=3, hp=2))),          # the residual rule before the face
                   "FRAM chunk at offset {6} (frame 1): hole_patch_count has bit 1 set but no RESD precedes it")
        self.fails(base(self.R1, (b"FRAM", face_frame(1, ref=3, hp=2))),
                   "FRAM chunk at offset {7} (frame 1): names face 3, which has not been sent")

class DecodeChecks(unittest.TestCase):
    """5.9: errors of the frame (frame 0 still decodes), in the order of add_frame_residual()."""
    def fails(self, pay, msg):
        d, offs = base((b"RESD", pay), (b"FRAM", face_frame(1)))
        it = decode_frames(d)
        self.assertEqual(next(it)[1], A_IMG)                   # frame 0: the stream is open, frame 0 shows
        with self.assertRaises(Exception) as cm: next(it)
        self.assertEqual(str(cm.exception), ("RESD #1 at offset %d: " % offs[6]) + msg)
    def test_truncated(self):
        self.fails(resd(1, 0, 0, 1, 1)[:RESIDUAL_HEADER_SIZE - 1], "residual header is truncated")
        self.fails(struct.pack("<I", 1), "residual header is truncated")
        self.fails(struct.pack("<IIIII", 1, 99, 0, 0, 0), "residual header is truncated")   # before the region
    def test_region_outside(self):
        good = lossless([(0, 0, 0)], 1, 1)
        for x, y, w, h in ((0, 0, 0, 1), (0, 0, 1, 0), (W, 0, 1, 1), (0, H, 1, 1), (5, 0, 4, 1), (0, 3, 1, 4),
                           (0xFFFFFFFF, 0, 2, 1),          # x + width wraps to 1 in 32 bits: still outside
                           (0, 1, 1, 0xFFFFFFFF), (0, 0, W + 1, H), (0, 0, 0xFFFFFFFF, 0xFFFFFFFF)):
            self.fails(resd(1, x, y, w, h, 0, good), "region is outside the frame")
        self.fails(resd(1, W, 0, 1, 1, 7, b""), "region is outside the frame")             # before the codec
    def test_unknown_codec(self):
        self.fails(resd(1, 0, 0, 1, 1, 2, lossless([(0, 0, 0)], 1, 1)), "unknown residual codec 2")
        self.fails(resd(1, 0, 0, 1, 1, 255, b""), "unknown residual codec 255")           # before the payload
    def test_payload(self):
        good = lossless([(1, 2, 3)] * 6, 3, 2)
        self.fails(resd(1, 1, 1, 3, 2, 0, b""), "residual: lossless keyframe: empty payload")
        self.fails(resd(1, 1, 1, 3, 2, 0, good + b"\0"),
                   "residual: lossless keyframe: zstd frame is %d bytes but the payload is %d (exactly one frame "
                   "expected)" % (len(good), len(good) + 1))
        # the residual is an image of the region's size, not the frame's
        self.fails(resd(1, 1, 1, 2, 3, 0, lossless([(0, 0, 0)] * (W * H), W, H)),
                   "residual: lossless keyframe: zstd frame declares %d bytes, expected 18 (2x3 x 3)" % (3 * W * H))
        self.fails(resd(1, 1, 1, 3, 2, 0, b"\0" + good[1:]),
                   "residual: lossless keyframe: payload is not a zstd frame (bad magic number)")
    def test_codec_1_payload(self):
        with self.assertRaises(Exception) as cm:
            list(decode_frames(base((b"RESD", resd(1, 0, 0, 2, 2, 1, b"")), (b"FRAM", face_frame(1)))[0]))
        self.assertRegex(str(cm.exception), r"^RESD #1 at offset [0-9]+: residual: AV1 keyframe: ")
        with self.assertRaises(Exception) as cm:
            list(decode_frames(base((b"RESD", resd(1, 0, 0, 2, 2, 1, b"\x12\x00\x0a")), (b"FRAM", face_frame(1)))[0]))
        self.assertRegex(str(cm.exception), r"^RESD #1 at offset [0-9]+: residual: ")
    def test_add_frame_residual_directly(self):
        D = [(3, 250, 128)] * 2
        out = add_frame_residual(resd(0, 6, 5, 2, 1, 0, lossless(D, 2, 1)), 99, 0, A_IMG, W, H)
        self.assertEqual(out[:-2], A_IMG[:-2])
        self.assertEqual(out[-2:], [added(p, D[0], 0) for p in A_IMG[-2:]])

class CommandLine(unittest.TestCase):
    def run_cli(self, d):
        with tempfile.NamedTemporaryFile(suffix=".mmv") as f:
            f.write(d); f.flush()
            env = dict(os.environ); env.pop("MMDEC_TRACE", None)
            return subprocess.run([sys.executable, os.path.join(HERE, "mmdec_spec.py"), f.name],
                                  capture_output=True, env=env)
    def test_md5s(self):
        D = [(100, 200, 255)] * 6
        d, _ = base((b"RESD", resd(1, 2, 1, 2, 3, 0, lossless(D, 2, 3))), (b"FRAM", face_frame(1)))
        r = self.run_cli(d)
        self.assertEqual(r.returncode, 0, r.stderr)
        exp = [A_IMG, [added(p, D[0], 0) if 2 <= i % W < 4 and 1 <= i // W < 4 else p for i, p in enumerate(A_IMG)]]
        self.assertEqual(r.stdout.decode(), "".join("%s  %d\n" % (hashlib.md5(bytes(v for p in img for v in p))
                                                                    .hexdigest(), f) for f, img in enumerate(exp)))
    def test_errors(self):
        d, offs = base((b"RESD", resd(1, 0, 0, 9, 1, 0, b"")), (b"FRAM", face_frame(1)))
        r = self.run_cli(d)
        self.assertEqual(r.returncode, 1)
        self.assertEqual(r.stdout.decode(), hashlib.md5(bytes(v for p in A_IMG for v in p)).hexdigest() + "  0\n")
        self.assertEqual(r.stderr.decode(), "frame 1: error: RESD #1 at offset %d: region is outside the frame\n" % offs[6])
        d, offs = base((b"FRAM", face_frame(1, hp=0)), (b"RESD", resd(1, 0, 0, 9, 1, 0, b"")))
        r = self.run_cli(d)
        self.assertEqual((r.returncode, r.stdout), (1, b""))
        self.assertEqual(r.stderr.decode(), "error: RESD chunk at offset %d: comes after the record of frame 1\n" % offs[7])

if __name__ == "__main__":
    unittest.main()

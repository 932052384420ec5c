"""Tests of the morphmap Python module (ctest python_module; see python/tests/run.py).

Environment (ctest sets them; the defaults are this checkout's):
  MORPHMAP_LIBMMDEC          the libmmdec.so under test (morphmap reads it)
  MORPHMAP_CONFORMANCE_DIR   conformance/ (streams, md5, invalid)
  MORPHMAP_BIN_DIR           build/bin, for the mmdec cross-check (skipped without it)
"""

import ctypes
import dataclasses
import fractions
import hashlib
import os
import pathlib
import re
import shutil
import struct
import subprocess
import sys

import numpy as np
import pytest

import morphmap

REPO = pathlib.Path(__file__).resolve().parents[2]
CONFORMANCE = pathlib.Path(os.environ.get("MORPHMAP_CONFORMANCE_DIR", REPO / "conformance"))
BIN_DIR = pathlib.Path(os.environ.get("MORPHMAP_BIN_DIR", REPO / "build" / "bin"))
STREAMS = sorted((CONFORMANCE / "streams").glob("*.mmv"))
INVALID = sorted((CONFORMANCE / "invalid").glob("*.mmv"))


def test_the_suite_is_there():
    assert len(STREAMS) >= 20, CONFORMANCE
    assert len(INVALID) >= 12, CONFORMANCE


def ids(paths):
    return [p.stem for p in paths]


def expected_md5s(stream):
    """conformance/md5/NAME.md5: '<md5>  <frame>' per frame, in frame order."""
    lines = (CONFORMANCE / "md5" / (stream.stem + ".md5")).read_text().splitlines()
    pairs = [line.split() for line in lines if line.strip()]
    assert [int(f) for _, f in pairs] == list(range(len(pairs))), stream.stem
    return [m for m, _ in pairs]


def md5(a):
    return hashlib.md5(np.ascontiguousarray(a).tobytes()).hexdigest()


# ---------------------------------------------------------------------------
# An independent reading of the container (spec.md 3.2-3.7): SEQH and the FRAM
# records, to check what the module reports against the bytes themselves.


@dataclasses.dataclass
class Container:
    version: tuple
    width: int
    height: int
    frame_rate: fractions.Fraction
    frame_count: int
    node_count: int
    face_count: int
    alpha: bool
    has_geometry: bool  # a GEOM chunk (version 2.0)
    frames: dict  # frame_index -> (frame_type, ref_id, t, t2, projective_param_count, hole_patch_count)


def read_container(path):
    data = path.read_bytes()
    assert data[:8] == b"\x8aMMV\r\n\x1a\n"
    major, minor = data[8], data[9]
    off = 12
    seqh, frames, geometry = None, {}, False
    while off + 12 <= len(data):
        size, kind = struct.unpack_from("<I4s", data, off)
        payload = data[off + 8:off + 8 + size]
        if kind == b"SEQH":
            seqh = struct.unpack("<II5BIIIIII", payload)
        elif kind == b"GEOM":
            geometry = True
        elif kind == b"FRAM":
            index, ftype, ref, t, t2, count_byte = struct.unpack_from("<IBIIIB", payload)
            nparams = count_byte & 0x7F
            if count_byte & 0x80:  # coded params (version 2.1): their size, then the arithmetic-coded bytes
                (coded_size,) = struct.unpack_from("<I", payload, 18)
                (holes,) = struct.unpack_from("<I", payload, 22 + coded_size)
            else:
                (holes,) = struct.unpack_from("<I", payload, 18 + 96 * nparams)
            frames[index] = (ftype, ref, t, t2, nparams, holes)
        off += 12 + size
    w, h, _, _, _, _, _, rate_num, rate_den, count, nodes, faces, flags = seqh
    return Container((major, minor), w, h, fractions.Fraction(rate_num, rate_den), count, nodes, faces,
                     bool(flags & 1), geometry, frames)


# ---------------------------------------------------------------------------
# The ctypes structs are mmdec.h's.


def test_settings_layout_is_the_documented_one():
    # mmdec.h: 72 bytes, offsets 0, 8, 16, 40, 48, 56, 60, 64 on LP64.
    if ctypes.sizeof(ctypes.c_void_p) != 8:
        pytest.skip("the documented offsets are LP64's")
    S = morphmap.MmdecSettings
    assert ctypes.sizeof(S) == 72
    names = ["n_threads", "padding0", "max_pixels", "allocator", "logger_cookie", "logger", "max_frame_delay",
             "output_alpha", "reserved"]
    assert [getattr(S, n).offset for n in names] == [0, 4, 8, 16, 40, 48, 56, 60, 64]


def test_struct_layouts_match_the_c_compiler(tmp_path):
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("cc")
    if not cc:
        pytest.skip("no C compiler (cc) to compare the struct layouts with")
    lines = ["#include <stdio.h>", "#include <stddef.h>", '#include "mmdec/mmdec.h"', "int main(void) {"]
    for name in morphmap.C_STRUCTS:
        lines.append(f'  printf("{name} size %zu align %zu\\n", sizeof({name}), _Alignof({name}));')
        for field, *_ in morphmap.C_STRUCTS[name]._fields_:
            lines.append(f'  printf("{name}.{field} offset %zu size %zu\\n", offsetof({name}, {field}), '
                         f"sizeof((({name}*)0)->{field}));")
    lines += ["  return 0;", "}"]
    src = tmp_path / "layout.c"
    src.write_text("\n".join(lines) + "\n")
    exe = tmp_path / "layout"
    subprocess.run([cc, "-std=c11", "-I", str(REPO / "decoder" / "include"), str(src), "-o", str(exe)],
                   check=True)
    c_says = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.splitlines()
    ours = []
    for name, s in morphmap.C_STRUCTS.items():
        ours.append(f"{name} size {ctypes.sizeof(s)} align {ctypes.alignment(s)}")
        for field, *_ in s._fields_:
            d = getattr(s, field)
            ours.append(f"{name}.{field} offset {d.offset} size {d.size}")
    assert ours == c_says


def test_every_c_struct_of_the_header_is_declared():
    header = (REPO / "decoder" / "include" / "mmdec" / "mmdec.h").read_text()
    structs = set(re.findall(r"typedef struct (\w+) \{", header))
    assert structs == set(morphmap.C_STRUCTS)


# ---------------------------------------------------------------------------
# Conformance: every stream decodes to its MD5s.


@pytest.mark.parametrize("stream", STREAMS, ids=ids(STREAMS))
def test_stream_matches_its_md5s(stream):
    want = expected_md5s(stream)
    c = read_container(stream)
    with morphmap.open(stream, alpha=True) as s:
        assert len(s) == len(want) == c.frame_count
        got = []
        for i in range(len(s)):
            a = s[i]
            assert a.dtype == np.uint8 and a.flags.c_contiguous and a.flags.owndata
            assert a.shape == (c.height, c.width, 4 if c.alpha else 3)
            got.append(md5(a))
        assert got == want


@pytest.mark.parametrize("stream", STREAMS, ids=ids(STREAMS))
def test_two_threads_give_the_same_md5s(stream):
    with morphmap.open(stream, alpha=True, threads=2) as s:
        assert [md5(f) for f in s] == expected_md5s(stream)


@pytest.mark.parametrize("stream", [p for p in STREAMS if p.stem.startswith("alpha_")],
                         ids=ids([p for p in STREAMS if p.stem.startswith("alpha_")]))
def test_alpha_stream_without_alpha_is_rgb_over_black(stream):
    with morphmap.open(stream) as rgb, morphmap.open(stream, alpha=True) as rgba:
        assert rgb.info.has_alpha and not rgb.alpha and rgba.alpha
        for i in range(len(rgb)):
            a, b = rgb[i], rgba[i]
            assert a.shape[2] == 3 and b.shape[2] == 4
            assert set(np.unique(b[..., 3])) <= {0, 255}
            assert not b[..., :3][b[..., 3] == 0].any()  # R = G = B = 0 where alpha is 0
            assert np.array_equal(a, b[..., :3])


def test_alpha_option_on_a_stream_without_alpha_gives_rgb():
    with morphmap.open(CONFORMANCE / "streams" / "odd_3x5.mmv", alpha=True) as s:
        assert not s.alpha and s[0].shape == (5, 3, 3)


# ---------------------------------------------------------------------------
# The sequence protocol.


def test_iteration_indexing_negative_indices_and_slices():
    stream = CONFORMANCE / "streams" / "lossless_slide_linear.mmv"
    want = expected_md5s(stream)
    with morphmap.open(stream) as s:
        n = len(s)
        frames = list(s)
        assert len(frames) == n == len(want)
        assert [md5(f) for f in frames] == want
        for i in range(n):
            assert np.array_equal(s[i], frames[i])
            assert np.array_equal(s[i - n], frames[i])
        assert md5(s[-1]) == want[-1]
        assert [md5(f) for f in s[1:7:2]] == want[1:7:2]
        assert [md5(f) for f in s[::-1]] == want[::-1]
        assert md5(s[np.int64(2)]) == want[2]
        for bad in (n, n + 1, -n - 1, 2**32, -(2**40)):
            with pytest.raises(IndexError):
                s[bad]
        with pytest.raises(TypeError):
            s[1.0]
        with pytest.raises(IndexError):
            s.frame_info(n)


def test_rows_are_copied_by_stride():
    # The library's own pictures have stride = 3 * width; an allocator's may
    # be wider. Only width * channels bytes of each row are pixels.
    h, w, stride = 3, 5, 64
    buf = (ctypes.c_uint8 * (stride * h))()
    want = np.arange(h * w * 4, dtype=np.uint8).reshape(h, w, 4)
    for y in range(h):
        row = want[y].tobytes()
        ctypes.memmove(ctypes.addressof(buf) + y * stride, row, len(row))
        ctypes.memset(ctypes.addressof(buf) + y * stride + len(row), 0xEE, stride - len(row))
    got = morphmap._copy_rows(ctypes.addressof(buf), stride, w, h, 4)
    assert got.shape == (h, w, 4) and got.flags.c_contiguous and np.array_equal(got, want)
    buf[0] ^= 0xFF
    assert got[0, 0, 0] == want[0, 0, 0]  # a copy
    assert np.array_equal(morphmap._copy_rows(ctypes.addressof(buf), stride, 1, 1, 3)[0, 0], [0xFF, 1, 2])
    with pytest.raises(ValueError):
        morphmap._copy_rows(ctypes.addressof(buf), 10, w, h, 3)


def test_frames_are_copies_owned_by_python():
    stream = CONFORMANCE / "streams" / "quadtree_1x1.mmv"
    with morphmap.open(stream) as s:
        a = s[1]
        a[:] = 7  # does not touch the library's picture
        assert md5(s[1]) == expected_md5s(stream)[1]
        b = s[2]
    assert s.closed
    assert md5(b) == expected_md5s(stream)[2]  # still valid after close
    with pytest.raises(ValueError, match="closed"):
        s[0]
    s.close()  # twice is fine


# ---------------------------------------------------------------------------
# Stream and frame information against the container's bytes.


# "3x5 frames", "61x37 (odd; ...", "12x10 orbit", "a 12x10 frame (4x8 ...": the
# last such size in the line; not "a 2x2 viewpoint lattice".
SIZE_IN_DESCRIPTION = r"(?:.*\D)?(\d+)x(\d+) (?:frames|\(|orbit|pan|frame)"


@pytest.mark.parametrize("stream", STREAMS, ids=ids(STREAMS))
def test_info_and_frame_info_match_the_container(stream):
    c = read_container(stream)
    with morphmap.open(stream) as s:
        i = s.info
        assert (i.width, i.height, i.frame_count) == (c.width, c.height, c.frame_count)
        assert i.frame_count == len(expected_md5s(stream))
        assert isinstance(i.frame_rate, fractions.Fraction) and i.frame_rate == c.frame_rate > 0
        assert (i.node_count, i.face_count) == (c.node_count, c.face_count)
        # 2.0 streams carry node geometry (GEOM); every other stream is 1.x.
        assert i.version == c.version and i.version[0] == (2 if c.has_geometry else 1)
        assert i.has_alpha is c.alpha is stream.stem.startswith("alpha_")
        for k in range(len(s)):
            fi = s.frame_info(k)
            ftype, ref, t, _, _, _ = c.frames[k]
            assert fi.kind == ("node", "face")[ftype]
            assert fi.ref_id == ref < (i.node_count if ftype == 0 else i.face_count)
            assert fi.t_units == t and fi.t == t / 65536 and 0.0 <= fi.t <= 1.0
            assert s.frame_info(k - len(s)) == fi
    # The descriptions that name the frame size ("3x5 frames", "61x37 (odd...").
    described = re.match(SIZE_IN_DESCRIPTION, stream.with_suffix(".txt").read_text())
    if described:
        assert (i.width, i.height) == (int(described[1]), int(described[2]))


def test_some_descriptions_name_the_size():
    # So that the check above is not vacuous.
    named = [p.stem for p in STREAMS if re.match(SIZE_IN_DESCRIPTION, p.with_suffix(".txt").read_text())]
    assert {"odd_3x5", "tiny_1x1", "projective_nearest_odd", "quadtree_256"} <= set(named)


# ---------------------------------------------------------------------------
# Views between the coded frames.


@pytest.mark.parametrize("stream", STREAMS, ids=ids(STREAMS))
def test_synthesize_equals_the_plain_face_frames(stream):
    # A face frame of an arc (t2 = 0) without its own projective params and
    # without a hole patch is exactly synthesize_view(face, t) (spec.md 5).
    c = read_container(stream)
    with morphmap.open(stream, alpha=True) as s:
        for k, (ftype, ref, t, t2, nparams, holes) in sorted(c.frames.items()):
            if ftype == 1 and t2 == 0 and nparams == 0 and holes == 0:
                fi = s.frame_info(k)
                assert np.array_equal(s.synthesize(fi.ref_id, fi.t), s[k]), f"frame {k}"
        for face in range(s.info.face_count):
            for t in (0.0, 0.3, 1.0):
                assert s.synthesize(face, t).shape == s[0].shape


def test_plain_face_frames_exist():
    # The check above compares frames of most streams.
    plain = [p.stem for p in STREAMS
             if any(f[0] == 1 and f[3] == 0 and f[4] == 0 and f[5] == 0 for f in read_container(p).frames.values())]
    assert len(plain) >= 10 and "t_at_0_and_1" in plain


# A few kinds of face (mmdec takes half a second to start): alpha, projective,
# three sources, hole patches (never applied to a view), an odd size.
CLI_STREAMS = [CONFORMANCE / "streams" / (n + ".mmv") for n in
               ("alpha_sprite_orbit", "projective_walk", "three_source_lattice", "patches_lossless_orbit", "odd_3x5")]


@pytest.mark.skipif(not (BIN_DIR / "mmdec").exists(), reason="no mmdec program in MORPHMAP_BIN_DIR")
@pytest.mark.parametrize("stream", CLI_STREAMS, ids=ids(CLI_STREAMS))
def test_synthesize_matches_mmdec_t(stream):
    # mmdec --t T --face F --md5: the same view through the C tool; T rounds
    # to the same 1/65536 (0.3 -> 19661).
    out = subprocess.run([str(BIN_DIR / "mmdec"), str(stream), "--t", "0.3", "--face", "0", "--md5", "-q"],
                         check=True, capture_output=True, text=True).stdout.split()
    assert out[1] == "face0@19661"
    with morphmap.open(stream, alpha=True) as s:
        assert md5(s.synthesize(0, 0.3)) == out[0]


def test_synthesize_refuses_what_is_not_there():
    with morphmap.open(CONFORMANCE / "streams" / "odd_3x5.mmv") as s:
        for bad in (-0.001, 1.0001, 2, float("nan"), float("inf"), -1):
            with pytest.raises(ValueError):
                s.synthesize(0, bad)
        with pytest.raises(ValueError):
            s.synthesize(-1, 0.5)
        with pytest.raises(morphmap.Error, match="face 999"):
            s.synthesize(999, 0.5)
        # t rounds to 1/65536: 1/131072 above a value is the next step up only from the half.
        assert np.array_equal(s.synthesize(0, 14165 / 65536), s.synthesize(0, (14165 + 0.49) / 65536))
        assert np.array_equal(s.synthesize(0, 14165 / 65536), s[1])


def test_motion_extent():
    with morphmap.open(CONFORMANCE / "streams" / "still_copy.mmv") as s:
        assert s.motion_extent(0, 0, 1) == 0.0  # faces without blocks
    with morphmap.open(CONFORMANCE / "streams" / "lossless_slide_linear.mmv") as s:
        for face in range(s.info.face_count):
            whole = s.motion_extent(face, 0.0, 1.0)
            assert isinstance(whole, float) and whole > 0
            assert whole == pytest.approx(s.motion_extent(face, 1.0, 0.0), abs=1e-9)
            assert s.motion_extent(face, 0.4, 0.4) == 0.0
            assert s.motion_extent(face, 0.0, 0.5) < whole
        with pytest.raises(morphmap.Error, match="face 999"):
            s.motion_extent(999, 0, 1)
        with pytest.raises(ValueError):
            s.motion_extent(0, 0, 1.5)


# ---------------------------------------------------------------------------
# Errors.


def expected_error(stream):
    return stream.with_suffix(".error").read_text().rstrip("\n")


def first_error(stream):
    """('open' | frame index, the morphmap.Error), as the conformance runner
    finds it: at open, else at the first frame that cannot be decoded."""
    try:
        s = morphmap.open(stream, alpha=True)
    except morphmap.Error as e:
        return "open", e
    with s:
        for k in range(len(s)):
            try:
                s[k]
            except morphmap.Error as e:
                return k, e
    return None, None


@pytest.mark.parametrize("stream", INVALID, ids=ids(INVALID))
def test_invalid_stream_raises_its_error(stream):
    where, e = first_error(stream)
    assert e is not None, "no error"
    assert e.message == expected_error(stream)
    assert e.path == stream and str(stream) in str(e) and e.message in str(e)
    assert e.code < 0
    if where == "open":
        assert e.frame is None
    else:
        assert e.frame == where and f"frame {where}" in str(e)


def test_container_errors_arise_at_open():
    for name in ("unknown_version", "truncated", "bad_checksum", "field_out_of_range"):
        stream = CONFORMANCE / "invalid" / (name + ".mmv")
        with pytest.raises(morphmap.Error) as info:
            morphmap.open(stream)
        assert info.value.message == expected_error(stream)


def test_missing_file():
    with pytest.raises(FileNotFoundError):
        morphmap.open(CONFORMANCE / "streams" / "no_such_stream.mmv")


def test_max_pixels():
    stream = CONFORMANCE / "streams" / "quadtree_256.mmv"  # 260x140
    with pytest.raises(morphmap.Error):
        morphmap.open(stream, max_pixels=260 * 140 - 1)
    with morphmap.open(stream, max_pixels=260 * 140) as s:
        assert s.info.width == 260


def test_library_version_and_a_missing_library():
    assert re.fullmatch(r"\d+\.\d+\.\d+", morphmap.library_version())
    # An explicit MORPHMAP_LIBMMDEC that is not there is an error, not a fallback.
    env = dict(os.environ, MORPHMAP_LIBMMDEC="/nonexistent/libmmdec.so")
    code = "import morphmap\ntry:\n morphmap.library_version()\nexcept OSError as e:\n print('OSError', e)\n"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    assert out.startswith("OSError") and "/nonexistent/libmmdec.so" in out

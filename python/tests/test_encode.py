"""morphmap.encode (libmmenc's C API): a synthetic scene encoded from numpy,
decoded back with morphmap.open and compared with the scene's exact frames;
bad input refused with morphmap.Error and no file left behind; the bytes
equal mmenc's for the same input (when MORPHMAP_BIN_DIR has mmenc)."""
import json
import os
import pathlib
import shutil
import struct
import subprocess
import zlib

import numpy as np
import pytest

import morphmap

W, H, N = 64, 48, 9
FX = FY = 56.0
CX, CY = W / 2, H / 2


def _texture(x, y):
    """Smooth colour on the plane (wavelengths of 10 px and more at its distance)."""
    r = 128 + 70 * np.sin(2 * np.pi * x / 1.3) * np.cos(2 * np.pi * y / 1.7)
    g = 128 + 80 * np.sin(2 * np.pi * (x + 0.6 * y) / 2.1)
    b = 120 + 60 * np.cos(2 * np.pi * (0.4 * x - y) / 1.1) + 40 * np.sin(2 * np.pi * x / 3.7)
    return np.clip(np.stack([r, g, b], -1), 0, 255)


def _pose(i):
    m = np.eye(4)
    m[0, 3] = 0.08 * i  # sideways, a little up: about 1 px a frame
    m[1, 3] = 0.02 * i
    return m


def _render(m):
    """Colour and planar depth of a textured plane through (0, 0, -5) with
    normal (0, 0.25, 1) (a depth ramp from top to bottom), seen by the camera
    cam_to_world = m with intrinsics FX, FY, CX, CY (spec.md 2.2)."""
    u, v = np.meshgrid(np.arange(W) + 0.5, np.arange(H) + 0.5)
    ray = np.stack([(u - CX) / FX, -(v - CY) / FY, -np.ones_like(u)], -1)  # at planar depth 1
    world_ray = ray @ m[:3, :3].T
    n = np.array([0.0, 0.25, 1.0])
    depth = ((np.array([0.0, 0.0, -5.0]) - m[:3, 3]) @ n) / (world_ray @ n)
    p = m[:3, 3] + depth[..., None] * world_ray
    return np.round(_texture(p[..., 0], p[..., 1])).astype(np.uint8), depth.astype(np.float32)


def _sequence():
    colors, depths, cameras = [], [], []
    for i in range(N):
        m = _pose(i)
        c, d = _render(m)
        colors.append(c)
        depths.append(d)
        cameras.append(dict(fx=FX, fy=FY, cx=CX, cy=CY, cam_to_world=m))
    return colors, depths, cameras


@pytest.fixture(scope="module")
def scene():
    return _sequence()


def _psnr(a, b):
    e = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
    return float("inf") if e == 0 else 10 * np.log10(255.0**2 / e)


def _decoded(path):
    with morphmap.open(path) as s:
        return s.info, [s.frame_info(i).kind for i in range(len(s))], list(s)


def test_struct_layouts_match_the_c_compiler(tmp_path):
    cc = shutil.which(os.environ.get("CC", "cc")) or shutil.which("cc")
    if not cc:
        pytest.skip("no C compiler (cc) to compare the struct layouts with")
    from morphmap import _encoder

    lines = ["#include <stdio.h>", "#include <stddef.h>", '#include "mmenc/mmenc.h"', "int main(void) {"]
    for name, cls in _encoder.C_STRUCTS.items():
        lines.append(f'printf("{name} %zu\\n", sizeof({name}));')
        for field, *_ in cls._fields_:
            lines.append(f'printf("{name}.{field} %zu\\n", offsetof({name}, {field}));')
    lines += ["return 0;", "}"]
    src = tmp_path / "layout.c"
    src.write_text("\n".join(lines) + "\n")
    exe = tmp_path / "layout"
    repo = pathlib.Path(__file__).resolve().parents[2]
    subprocess.run([cc, "-std=c11", "-I", str(repo / "encoder" / "include"), str(src), "-o", str(exe)], check=True)
    expected = []
    for name, cls in _encoder.C_STRUCTS.items():
        expected.append(f"{name} {ctypes_sizeof(cls)}")
        expected += [f"{name}.{f} {getattr(cls, f).offset}" for f, *_ in cls._fields_]
    assert subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split("\n")[:-1] == expected


def ctypes_sizeof(cls):
    import ctypes

    return ctypes.sizeof(cls)


def test_lossy_roundtrip(scene, tmp_path):
    colors, depths, cameras = scene
    path = tmp_path / "plane.mmv"
    stats = morphmap.encode(path, colors, depths, cameras, quality=90, keyint=4)
    assert stats.bytes == path.stat().st_size > 0 and stats.frames == N and (stats.width, stats.height) == (W, H)
    info, kinds, frames = _decoded(path)
    assert (info.width, info.height, info.frame_count) == (W, H, N)
    assert info.frame_rate == 30
    assert kinds == ["node", "face", "face", "face"] * 2 + ["node"]
    node = [_psnr(frames[i], colors[i]) for i in (0, 4, 8)]
    between = [_psnr(frames[i], colors[i]) for i in range(N) if i % 4]
    # Measured: keyframes 46.1 dB, in-betweens 42.8..44.7 dB.
    assert min(node) > 40, node
    assert min(between) > 35, between


def test_lossless_keyframes_are_exact(scene, tmp_path):
    colors, depths, cameras = scene
    path = tmp_path / "plane.mmv"
    morphmap.encode(path, colors, depths, cameras, lossless=True, keyint=4)
    info, kinds, frames = _decoded(path)
    assert info.frame_count == N
    for i, k in enumerate(kinds):
        if k == "node":
            assert np.array_equal(frames[i], colors[i]), i
        else:  # measured: 43.9..46.9 dB
            assert _psnr(frames[i], colors[i]) > 35, i


def test_defaults_are_mmencs_auto_keyframes(scene, tmp_path):
    colors, depths, cameras = scene
    path = tmp_path / "plane.mmv"
    cams = [morphmap.Camera(c["fx"], c["fy"], c["cx"], c["cy"], c["cam_to_world"][:3]) for c in cameras]
    morphmap.encode(str(path), np.stack(colors), np.stack(depths).astype(np.float64), cams)
    info, kinds, frames = _decoded(path)
    # --keyint auto: the plane interpolates well, so only the ends are keyframes.
    assert kinds[0] == kinds[-1] == "node" and kinds.count("node") == 2
    # Measured: 40.9..42.7 dB at quality 80.
    assert min(_psnr(f, c) for f, c in zip(frames, colors)) > 35


def test_sky_is_accepted(tmp_path):
    c, d = _render(np.eye(4))
    d = d.copy()
    d[:8] = np.inf  # the top rows are background
    path = tmp_path / "sky.mmv"
    morphmap.encode(path, [c, c], [d, d], [dict(fx=FX, fy=FY, cx=CX, cy=CY, cam_to_world=np.eye(4))] * 2,
                    lossless=True)
    _, _, frames = _decoded(path)
    assert np.array_equal(frames[0], c) and np.array_equal(frames[1], c)


def test_an_existing_file_is_replaced_whole(scene, tmp_path):
    colors, depths, cameras = scene
    path = tmp_path / "out.mmv"
    path.write_bytes(b"old")
    morphmap.encode(path, colors[:2], depths[:2], cameras[:2], keyint=1)
    assert _decoded(path)[0].frame_count == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.mmv"]


def _bad(tmp_path, colors, depths, cameras, match, **kw):
    path = tmp_path / "bad.mmv"
    with pytest.raises(morphmap.Error, match=match) as e:
        morphmap.encode(path, colors, depths, cameras, **kw)
    assert list(tmp_path.iterdir()) == [], "a refused encode left a file"
    assert os.fspath(path) in str(e.value)
    return e.value


def test_bad_input_is_refused_with_nothing_written(scene, tmp_path):
    colors, depths, cameras = scene
    c2, d2, k2 = colors[:2], depths[:2], cameras[:2]
    _bad(tmp_path, c2, d2[:1], k2, "2 colour frames but 1 depth frames")
    _bad(tmp_path, c2, d2, k2[:1], "1 cameras for 2 frames")
    _bad(tmp_path, [], [], [], "no frames")
    _bad(tmp_path, [c2[0], c2[1][:, :32]], d2, k2, "colour frame 1 is 32x48, frame 0 64x48")
    _bad(tmp_path, c2, [d2[0], d2[1][:40]], k2, r"depth frame 1 has shape \(40, 64\)")
    _bad(tmp_path, [c.astype(np.float32) for c in c2], d2, k2, "colour frame 0 has dtype float32, not uint8")
    _bad(tmp_path, [c[..., 0] for c in c2], d2, k2, r"not height x width x 3")
    _bad(tmp_path, c2, [d.astype(np.uint16) for d in d2], k2, "depth frame 0 has dtype uint16, not float32")
    _bad(tmp_path, c2, d2, k2, "keyint = 0 is not a positive integer", keyint=0)
    _bad(tmp_path, c2, d2, k2, "quality 101 is outside 0..100", quality=101)


def test_bad_cameras_and_depth_are_refused_by_the_library(scene, tmp_path):
    colors, depths, cameras = scene
    c2, d2 = colors[:2], depths[:2]

    def cams(i, **change):
        k = [dict(c) for c in cameras[:2]]
        k[i].update(change)
        return k

    nan_pose = cameras[1]["cam_to_world"].copy()
    nan_pose[0, 3] = np.nan
    e = _bad(tmp_path, c2, d2, cams(1, cam_to_world=nan_pose), r"camera of frame 1: cam_to_world\[0\]\[3\] is nan")
    assert e.code == -22  # EINVAL
    _bad(tmp_path, c2, d2, cams(0, fx=float("nan")), "camera of frame 0: fx is nan, not a finite number")
    _bad(tmp_path, c2, d2, cams(0, fy=-1.0), "focal lengths must be positive")
    _bad(tmp_path, c2, d2, cams(1, cam_to_world=np.diag([2.0, 1, 1, 1])), "not orthonormal")
    _bad(tmp_path, c2, d2, cams(1, cam_to_world=np.diag([-1.0, 1, 1, 1])), "reflection")
    _bad(tmp_path, c2, d2, cams(1, cam_to_world=np.ones((4, 4))), r"bottom row is \[1.0, 1.0, 1.0, 1.0\]")
    _bad(tmp_path, c2, d2, cams(1, cam_to_world=np.eye(3)), r"shape \(3, 3\), not 4x4 or 3x4")
    _bad(tmp_path, c2, d2, [{"fx": 1.0}] * 2, "camera 0: missing fy, cx, cy, cam_to_world")
    bad = d2[1].copy()
    bad[5, 7] = np.nan
    _bad(tmp_path, c2, [d2[0], bad], cameras[:2], r"depth of frame 1: NaN depth at pixel \(7, 5\)")
    bad[5, 7] = 0
    _bad(tmp_path, c2, [d2[0], bad], cameras[:2], r"depth 0 at pixel \(7, 5\)")


def test_missing_directory_raises_oserror(scene, tmp_path):
    colors, depths, cameras = scene
    with pytest.raises(FileNotFoundError):
        morphmap.encode(tmp_path / "no" / "x.mmv", colors[:2], depths[:2], cameras[:2], keyint=1)


# -- the same input through mmenc (transforms.json, PNG colour, PFM depth)


def _write_png(path, rgb):
    h, w, _ = rgb.shape
    raw = b"".join(b"\0" + rgb[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
                     chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def _write_pfm(path, depth):
    h, w = depth.shape
    # Rows bottom to top; a negative scale says little-endian.
    path.write_bytes(f"Pf\n{w} {h}\n-1.0\n".encode() + np.ascontiguousarray(depth[::-1], "<f4").tobytes())


def test_bytes_equal_mmencs(scene, tmp_path):
    bin_dir = os.environ.get("MORPHMAP_BIN_DIR")
    mmenc = pathlib.Path(bin_dir) / "mmenc" if bin_dir else None
    if not mmenc or not mmenc.exists():
        pytest.skip("no mmenc in MORPHMAP_BIN_DIR")
    colors, depths, cameras = scene
    frames = []
    for i, (c, d, k) in enumerate(zip(colors, depths, cameras)):
        _write_png(tmp_path / f"{i}.png", c)
        _write_pfm(tmp_path / f"{i}.pfm", d)
        frames.append({"file_path": f"{i}.png", "depth_file_path": f"{i}.pfm",
                       "transform_matrix": k["cam_to_world"].tolist()})
    (tmp_path / "transforms.json").write_text(json.dumps({
        "fl_x": FX, "fl_y": FY, "cx": CX, "cy": CY, "w": W, "h": H, "depth_kind": "planar", "frames": frames}))
    for kw, args in [({}, []), ({"quality": 90, "keyint": 4}, ["--quality", "90", "--keyint", "4"]),
                     ({"lossless": True, "keyint": 3}, ["--lossless", "--keyint", "3"])]:
        ref = tmp_path / "ref.mmv"
        r = subprocess.run([str(mmenc), "-q", str(tmp_path / "transforms.json"), "-o", str(ref)] + args,
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        ours = tmp_path / "ours.mmv"
        morphmap.encode(ours, colors, depths, cameras, **kw)
        assert ours.read_bytes() == ref.read_bytes(), kw


def test_c_api_refuses_null_and_empty_input():
    import ctypes

    from morphmap import _encoder

    lib = morphmap.load_encoder_library()
    err = ctypes.create_string_buffer(200)
    out = ctypes.POINTER(ctypes.c_uint8)()
    size = ctypes.c_size_t(7)

    def call(s, w, h, n, rgb=None, depth=None, cams=None, out_p=ctypes.byref(out), size_p=ctypes.byref(size)):
        r = lib.mmenc_encode(s, w, h, n, rgb, depth, cams, out_p, size_p, err, len(err))
        return r, err.value.decode()

    assert call(None, 8, 8, 1) == (-22, "rgb, depth and cameras must not be NULL")
    assert not out and size.value == 0
    assert call(None, 0, 8, 1) == (-22, "frames of 0x8 are empty")
    assert call(None, 8, 8, 0) == (-22, "a sequence needs at least one frame")
    assert call(None, 20000, 8, 1) == (-22, "frames of 20000x8 exceed the format's 16384 limit")
    assert call(None, 8, 8, 1, out_p=None) == (-22, "out_bytes and out_size must not be NULL")
    s = _encoder.MmencSettings()  # all zero: size 0
    assert call(ctypes.byref(s), 8, 8, 1)[1].startswith("MmencSettings.size is 0")
    lib.mmenc_default_settings(ctypes.byref(s))
    assert s.size == ctypes.sizeof(s) == 64 and s.quality == 80 and s.keyint == 0 and s.threshold == 1.0
    s.reserved[1] = 1
    assert call(ctypes.byref(s), 8, 8, 1) == (-22, "MmencSettings.reserved must be zero")
    nulls = (ctypes.c_void_p * 1)()
    cams = (_encoder.MmencCamera * 1)()
    assert call(None, 8, 8, 1, nulls, nulls, cams) == (-22, "rgb[0] is NULL")
    # A message is cut to the buffer, NUL-terminated; a NULL buffer of size 0 is fine.
    small = ctypes.create_string_buffer(b"xxxxxxxx", 8)
    assert lib.mmenc_encode(None, 0, 0, 0, None, None, None, None, None, small, 8) == -22
    assert small.value == b"out_byt"
    assert lib.mmenc_encode(None, 0, 0, 0, None, None, None, None, None, None, 0) == -22
    assert lib.mmenc_error_string(-22) == b"invalid argument"
    assert morphmap.encoder_version() == morphmap.library_version()


def test_views_of_the_frames_cameras_are_the_frames(scene, tmp_path):
    # Stream.view(camera) (issue 19's camera API): at a node's own camera the
    # node itself; at an in-between's camera within the rounding of its
    # coded params (docs/api.md: PSNR >= 40 dB); between two frames a view
    # of its own; a camera off the path served from the nearest arc.
    colors, depths, cameras = scene
    path = tmp_path / "plane.mmv"
    morphmap.encode(path, colors, depths, cameras, lossless=True, keyint=4)
    with morphmap.open(path) as s:
        for i, cam in enumerate(cameras):
            view, place = s.view(cam, with_place=True)
            frame = s[i]
            if i % 4 == 0:
                assert np.array_equal(view, frame), i
            else:
                assert place.face_id == i // 4 and abs(place.t - (i % 4) / 4) < 0.02, (i, place)
                assert _psnr(view, frame) >= 40, (i, _psnr(view, frame))
            assert place.distance < 1e-6, (i, place)
        half = dict(cameras[1])
        half["cam_to_world"] = (np.asarray(cameras[1]["cam_to_world"]) + np.asarray(cameras[2]["cam_to_world"])) / 2
        view, place = s.view(half, with_place=True)
        assert place.face_id == 0 and abs(place.t - 0.375) < 0.01, place
        off = dict(cameras[2])
        pose = np.array(cameras[2]["cam_to_world"], dtype=float)
        pose[2, 3] += 0.5
        off["cam_to_world"] = pose
        _, place = s.view(off, with_place=True)
        assert place.face_id == 0 and place.distance > 0.4, place
        bad = dict(cameras[1], fx=0.0)
        with pytest.raises(morphmap.Error, match="focal"):
            s.view(bad)
        with pytest.raises(morphmap.Error, match="camera"):
            s.view({"fx": 1})

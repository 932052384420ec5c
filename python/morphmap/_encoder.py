"""morphmap.encode: numpy colour, depth and cameras in, a stream file out.

Pure Python over libmmenc's C API (encoder/include/mmenc/mmenc.h) through
ctypes. The library is found, in this order, at $MORPHMAP_LIBMMENC, in the
build tree this file sits in (build/lib/libmmenc.so), then by
ctypes.util.find_library.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import dataclasses
import errno
import fractions
import numbers
import os
import tempfile
import threading
from ctypes import POINTER, Structure, c_char_p, c_double, c_int, c_int32, c_size_t, c_uint8, c_uint32, c_void_p

import numpy as np

from . import Error

# ---------------------------------------------------------------------------
# The C declarations of mmenc.h, field for field.

MMENC_KEYINT_AUTO = 0
MMENC_KEYINT_RD = -1


class MmencSettings(Structure):
    _fields_ = [
        ("size", c_uint32),
        ("quality", c_int32),
        ("keyint", c_int32),
        ("lossless", c_uint32),
        ("threshold", c_double),
        ("psnr_target", c_double),
        ("max_keyint", c_int32),
        ("speed", c_int32),
        ("fps_num", c_uint32),
        ("fps_den", c_uint32),
        ("hole_patches", c_uint32),
        ("reserved", c_uint32 * 3),
    ]


class MmencCamera(Structure):
    _fields_ = [
        ("fx", c_double),
        ("fy", c_double),
        ("cx", c_double),
        ("cy", c_double),
        ("cam_to_world", c_double * 12),  # the top three rows, row-major
    ]


C_STRUCTS = {"MmencSettings": MmencSettings, "MmencCamera": MmencCamera}

_PROTOTYPES = {
    "mmenc_version": (c_char_p, []),
    "mmenc_default_settings": (None, [POINTER(MmencSettings)]),
    "mmenc_encode": (c_int, [POINTER(MmencSettings), c_uint32, c_uint32, c_uint32, POINTER(c_void_p),
                             POINTER(c_void_p), POINTER(MmencCamera), POINTER(POINTER(c_uint8)),
                             POINTER(c_size_t), ctypes.c_char_p, c_size_t]),
    "mmenc_free": (None, [POINTER(c_uint8)]),
    "mmenc_error_string": (c_char_p, [c_int]),
}

_lib = None
_lib_lock = threading.Lock()


def _candidates():
    env = os.environ.get("MORPHMAP_LIBMMENC")
    if env:
        return [env]  # set: exactly this one, no silent fallback
    out = []
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    in_tree = os.path.join(repo, "build", "lib", "libmmenc.so")
    if os.path.exists(in_tree):
        out.append(in_tree)
    found = ctypes.util.find_library("mmenc")
    if found:
        out.append(found)
    return out


def load_encoder_library(path=None):
    """Loads libmmenc (path, else the search above) once; returns the ctypes.CDLL."""
    global _lib
    with _lib_lock:
        if _lib is not None and path is None:
            return _lib
        candidates = [os.fspath(path)] if path is not None else _candidates()
        if not candidates:
            raise OSError("morphmap: libmmenc not found: set MORPHMAP_LIBMMENC to the path of libmmenc.so "
                          "(e.g. build/lib/libmmenc.so; CMake target mmenc_shared)")
        lib = ctypes.CDLL(candidates[0])
        for name, (restype, argtypes) in _PROTOTYPES.items():
            fn = getattr(lib, name)
            fn.restype = restype
            fn.argtypes = argtypes
        _lib = lib
        return lib


def encoder_version():
    """mmenc_version(): the loaded libmmenc's version string."""
    return load_encoder_library().mmenc_version().decode()


# ---------------------------------------------------------------------------


@dataclasses.dataclass
class Camera:
    """A pinhole camera (spec.md 2.2): focal lengths fx, fy and principal point
    cx, cy in pixels ((0, 0) is the top-left corner of the top-left pixel),
    and cam_to_world, a rigid 4x4 (or 3x4) pose in OpenGL axes (+X right, +Y
    up, looking down -Z), as transforms.json's transform_matrix."""

    fx: float
    fy: float
    cx: float
    cy: float
    cam_to_world: np.ndarray = dataclasses.field(default_factory=lambda: np.eye(4))


@dataclasses.dataclass(frozen=True)
class EncodeStats:
    path: str
    bytes: int  # the stream's size
    frames: int
    width: int
    height: int

    @property
    def bits_per_pixel(self):
        return 8.0 * self.bytes / (self.frames * self.width * self.height)


def _fail(message, path, frame=None):
    return Error(message, path, -errno.EINVAL, frame)


def _c_camera(cam, i, path):
    if isinstance(cam, dict):
        missing = [k for k in ("fx", "fy", "cx", "cy", "cam_to_world") if k not in cam]
        if missing:
            raise _fail(f"camera {i}: missing {', '.join(missing)} (keys fx, fy, cx, cy, cam_to_world)", path, i)
        get = cam.__getitem__
    else:
        get = lambda k: getattr(cam, k)  # noqa: E731
    out = MmencCamera()
    for k in ("fx", "fy", "cx", "cy"):
        v = get(k)
        if not isinstance(v, numbers.Real):
            raise _fail(f"camera {i}: {k} = {v!r} is not a number", path, i)
        setattr(out, k, float(v))  # NaN and inf are the library's to refuse, with its message
    try:
        m = np.asarray(get("cam_to_world"), dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise _fail(f"camera {i}: cam_to_world is not a matrix of numbers ({e})", path, i) from None
    if m.shape not in ((4, 4), (3, 4)):
        raise _fail(f"camera {i}: cam_to_world has shape {m.shape}, not 4x4 or 3x4", path, i)
    if m.shape == (4, 4) and not np.allclose(m[3], (0, 0, 0, 1), rtol=0, atol=1e-6):
        raise _fail(f"camera {i}: cam_to_world's bottom row is {m[3].tolist()}, not (0, 0, 0, 1)", path, i)
    out.cam_to_world[:] = [float(x) for x in m[:3].reshape(12)]
    return out


def _frames(colors, depths, path):
    """The frames as C-contiguous uint8 HxWx3 and float32 HxW arrays."""
    colors = list(colors)
    depths = list(depths)
    if len(colors) != len(depths):
        raise _fail(f"{len(colors)} colour frames but {len(depths)} depth frames", path)
    if not colors:
        raise _fail("no frames to encode", path)
    rgb, dep = [], []
    shape = None
    for i, (c, d) in enumerate(zip(colors, depths)):
        c = np.asarray(c)
        d = np.asarray(d)
        if c.dtype != np.uint8:
            raise _fail(f"colour frame {i} has dtype {c.dtype}, not uint8", path, i)
        if c.ndim != 3 or c.shape[2] != 3:
            raise _fail(f"colour frame {i} has shape {c.shape}, not height x width x 3", path, i)
        if shape is None:
            shape = c.shape[:2]
        if c.shape[:2] != shape:
            raise _fail(f"colour frame {i} is {c.shape[1]}x{c.shape[0]}, frame 0 {shape[1]}x{shape[0]}", path, i)
        if d.dtype not in (np.float32, np.float64):
            raise _fail(f"depth frame {i} has dtype {d.dtype}, not float32", path, i)
        if d.shape != shape:
            raise _fail(f"depth frame {i} has shape {d.shape}, its colour frame {shape}", path, i)
        rgb.append(np.ascontiguousarray(c))
        dep.append(np.ascontiguousarray(d, dtype=np.float32))
    return rgb, dep, shape


def _keyint(keyint, path):
    if keyint == "auto":
        return MMENC_KEYINT_AUTO
    if keyint == "rd":
        return MMENC_KEYINT_RD
    if isinstance(keyint, numbers.Integral) and not isinstance(keyint, bool) and 1 <= keyint <= 2**31 - 1:
        return int(keyint)
    raise _fail(f"keyint = {keyint!r} is not a positive integer, 'auto' or 'rd'", path)


def _write_atomically(path, data):
    """data to path through a temporary file in the same directory, renamed
    over it: the path holds the old file or the whole new one, never part."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix="." + os.path.basename(path) + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # as open() would create it, not mkstemp's 0600
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def encode(path, colors, depths, cameras, *, quality=80, keyint="auto", lossless=False, threshold=1.0,
           psnr_target=35.0, max_keyint=64, speed=6, fps=30, patches=False):
    """Encodes a sequence into the stream file `path` (written whole or not
    at all: through a temporary file renamed over it).

    colors: frames, each height x width x 3 uint8 (R, G, B); depths: each
    height x width float32 (float64 is converted), planar depth (spec.md 2.3)
    in the units of the camera translation, +inf for background (sky);
    cameras: morphmap.Camera objects or dicts with fx, fy, cx, cy and
    cam_to_world (4x4 or 3x4, OpenGL axes). The settings are mmenc's
    options, with its defaults: quality (0..100, lossy keyframes), keyint
    (N, 'auto' or 'rd'), lossless, threshold (px), psnr_target (dB, keyint
    'auto'), max_keyint, speed (AV1 0..9), fps (a number or Fraction),
    patches (hole patches). The same input and settings give mmenc's bytes.

    Returns EncodeStats. Raises morphmap.Error for input the encoder refuses
    (shapes, dtypes, a camera that is not finite or not rigid, depth <= 0 or
    NaN), with nothing written.
    """
    rgb, dep, (height, width) = _frames(colors, depths, path)
    cameras = list(cameras)
    if len(cameras) != len(rgb):
        raise _fail(f"{len(cameras)} cameras for {len(rgb)} frames", path)
    n = len(rgb)
    cams = (MmencCamera * n)(*[_c_camera(c, i, path) for i, c in enumerate(cameras)])

    lib = load_encoder_library()
    s = MmencSettings()
    lib.mmenc_default_settings(ctypes.byref(s))
    if isinstance(quality, bool) or not isinstance(quality, numbers.Integral):
        raise _fail(f"quality = {quality!r} is not an integer in 0..100", path)
    s.quality = max(-1, min(int(quality), 101))  # out of range: the library's message
    s.keyint = _keyint(keyint, path)
    s.lossless = 1 if lossless else 0
    s.threshold = float(threshold)
    s.psnr_target = float(psnr_target)
    s.max_keyint = max(0, min(int(max_keyint), 2**31 - 1))
    s.speed = max(-1, min(int(speed), 10))
    try:
        rate = fractions.Fraction(fps)
    except (TypeError, ValueError):
        raise _fail(f"fps = {fps!r} is not a number", path) from None
    if rate <= 0 or rate.numerator > 0xFFFFFFFF or rate.denominator > 0xFFFFFFFF:
        raise _fail(f"fps = {fps!r} is not a positive rate N/D with 32-bit N and D", path)
    s.fps_num, s.fps_den = rate.numerator, rate.denominator
    s.hole_patches = 1 if patches else 0

    rgb_ptrs = (c_void_p * n)(*[a.ctypes.data for a in rgb])
    dep_ptrs = (c_void_p * n)(*[a.ctypes.data for a in dep])
    out = POINTER(c_uint8)()
    size = c_size_t()
    err = ctypes.create_string_buffer(1024)
    if width > 0xFFFFFFFF or height > 0xFFFFFFFF or n > 0xFFFFFFFF:
        raise _fail(f"{n} frames of {width}x{height} are too many or too large", path)
    # ctypes drops the GIL for the call: other Python threads run meanwhile.
    r = lib.mmenc_encode(ctypes.byref(s), width, height, n, rgb_ptrs, dep_ptrs, cams, ctypes.byref(out),
                         ctypes.byref(size), err, len(err))
    if r < 0:
        message = err.value.decode("utf-8", "replace") or lib.mmenc_error_string(r).decode()
        if r == -errno.ENOMEM:
            raise MemoryError(message)
        raise Error(message, path, r)
    try:
        data = ctypes.string_at(out, size.value)
    finally:
        lib.mmenc_free(out)
    _write_atomically(path, data)
    return EncodeStats(path=os.fspath(path), bytes=len(data), frames=n, width=width, height=height)

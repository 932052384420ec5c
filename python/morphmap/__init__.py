"""morphmap: decode (and encode) morph-map streams (.mmv) from Python.

Pure Python over the public C API of libmmdec (decoder/include/mmdec/mmdec.h)
through ctypes; frames come out as numpy arrays.

    import morphmap
    with morphmap.open("scene.mmv") as s:
        print(s.info.width, s.info.height, len(s), s.info.frame_rate)
        first = s[0]                      # height x width x 3, uint8 (R, G, B)
        for frame in s:                   # every frame, in order
            ...
        view = s.synthesize(0, 0.25)      # face 0 at t = 0.25

The library is found, in this order, at $MORPHMAP_LIBMMDEC, in the build tree
this file sits in (build/lib/libmmdec.so), then by ctypes.util.find_library.

morphmap.encode(path, colors, depths, cameras, ...) encodes numpy frames
through libmmenc (encoder/include/mmenc/mmenc.h; $MORPHMAP_LIBMMENC, else
build/lib/libmmenc.so); see morphmap._encoder.
"""

from __future__ import annotations

import builtins
import ctypes
import ctypes.util
import dataclasses
import errno
import fractions
import math
import operator
import os
import threading
from ctypes import (CFUNCTYPE, POINTER, Structure, c_char_p, c_double, c_int, c_int64, c_ssize_t, c_uint8,
                    c_uint32, c_uint64, c_void_p)

import numpy as np

__all__ = ["open", "Stream", "StreamInfo", "FrameInfo", "ViewPlace", "Error", "library_version", "load_library", "encode",
           "Camera", "EncodeStats", "encoder_version", "load_encoder_library"]

# ---------------------------------------------------------------------------
# The C declarations of mmdec.h, field for field (tests/test_morphmap.py
# compares sizes and offsets with a C compiler's).

MMDEC_PIXEL_RGB24 = 0
MMDEC_PIXEL_RGBA32 = 1
MMDEC_FRAME_NODE = 0
MMDEC_FRAME_FACE = 1
T_ONE = 65536  # t is in 1/65536


class MmdecPicture(Structure):
    _fields_ = [
        ("data", c_void_p),  # uint8_t*
        ("stride", c_ssize_t),  # ptrdiff_t
        ("width", c_uint32),
        ("height", c_uint32),
        ("format", c_int),  # MmdecPixelFormat
        ("frame_index", c_uint32),
        ("ref", c_void_p),
        ("timestamp", c_int64),
        ("user_data", c_void_p),
        ("allocator_data", c_void_p),
    ]


AllocPictureFn = CFUNCTYPE(c_int, POINTER(MmdecPicture), c_void_p)
ReleasePictureFn = CFUNCTYPE(None, POINTER(MmdecPicture), c_void_p)
LoggerFn = CFUNCTYPE(None, c_void_p, c_int, c_char_p)


class MmdecPicAllocator(Structure):
    _fields_ = [
        ("cookie", c_void_p),
        ("alloc_picture", AllocPictureFn),
        ("release_picture", ReleasePictureFn),
    ]


class MmdecSettings(Structure):
    _fields_ = [
        ("n_threads", c_int),
        ("padding0", c_uint32),
        ("max_pixels", c_uint64),
        ("allocator", MmdecPicAllocator),
        ("logger_cookie", c_void_p),
        ("logger", LoggerFn),
        ("max_frame_delay", c_uint32),
        ("output_alpha", c_uint32),
        ("reserved", c_uint8 * 8),
    ]


class MmdecStreamInfo(Structure):
    _fields_ = [
        ("width", c_uint32),
        ("height", c_uint32),
        ("frame_count", c_uint32),
        ("frame_rate_num", c_uint32),
        ("frame_rate_den", c_uint32),
        ("node_count", c_uint32),
        ("face_count", c_uint32),
        ("version_major", c_uint32),
        ("version_minor", c_uint32),
        ("has_alpha", c_uint32),
        ("reserved", c_uint8 * 24),
    ]


class MmdecFrameInfo(Structure):
    _fields_ = [
        ("kind", c_int),  # MmdecFrameKind
        ("ref_id", c_uint32),
        ("t", c_uint32),
    ]


class MmdecCamera(Structure):
    _fields_ = [
        ("fx", c_double),
        ("fy", c_double),
        ("cx", c_double),
        ("cy", c_double),
        ("cam_to_world", c_double * 12),  # 3x4, row-major
    ]


class MmdecViewPlace(Structure):
    _fields_ = [
        ("face_id", c_uint32),
        ("t", c_uint32),
        ("t2", c_uint32),
        ("reserved", c_uint32),
        ("distance", c_double),
    ]


class MmdecDataProps(Structure):  # streaming (mmdec_send_data); not used here yet
    _fields_ = [
        ("timestamp", c_int64),
        ("user_data", c_void_p),
        ("reserved", c_uint8 * 48),
    ]


C_STRUCTS = {
    "MmdecPicture": MmdecPicture,
    "MmdecPicAllocator": MmdecPicAllocator,
    "MmdecSettings": MmdecSettings,
    "MmdecStreamInfo": MmdecStreamInfo,
    "MmdecFrameInfo": MmdecFrameInfo,
    "MmdecDataProps": MmdecDataProps,
    "MmdecCamera": MmdecCamera,
    "MmdecViewPlace": MmdecViewPlace,
}

_Ctx = c_void_p  # MmdecContext*

_PROTOTYPES = {
    "mmdec_version": (c_char_p, []),
    "mmdec_default_settings": (None, [POINTER(MmdecSettings)]),
    "mmdec_open": (c_int, [POINTER(_Ctx), c_char_p, ctypes.c_size_t, POINTER(MmdecSettings)]),
    "mmdec_get_info": (c_int, [_Ctx, POINTER(MmdecStreamInfo)]),
    "mmdec_get_frame_info": (c_int, [_Ctx, c_uint32, POINTER(MmdecFrameInfo)]),
    "mmdec_decode_frame": (c_int, [_Ctx, c_uint32, POINTER(MmdecPicture)]),
    "mmdec_synthesize": (c_int, [_Ctx, c_uint32, c_uint32, POINTER(MmdecPicture)]),
    "mmdec_synthesize_at": (c_int, [_Ctx, c_uint32, c_uint32, c_uint32, POINTER(MmdecPicture)]),
    "mmdec_synthesize_camera": (c_int, [_Ctx, POINTER(MmdecCamera), POINTER(MmdecPicture), POINTER(MmdecViewPlace)]),
    "mmdec_motion_extent": (c_int, [_Ctx, c_uint32, c_uint32, c_uint32, POINTER(c_double)]),
    "mmdec_picture_unref": (None, [POINTER(MmdecPicture)]),
    "mmdec_last_error": (c_char_p, [_Ctx]),
    "mmdec_error_string": (c_char_p, [c_int]),
    "mmdec_close": (None, [POINTER(_Ctx)]),
}

_lib = None
_lib_lock = threading.Lock()


def _candidates():
    env = os.environ.get("MORPHMAP_LIBMMDEC")
    if env:
        return [env]  # set: exactly this one, no silent fallback
    out = []
    # python/morphmap/__init__.py in a checkout: its build tree's library.
    repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    in_tree = os.path.join(repo, "build", "lib", "libmmdec.so")
    if os.path.exists(in_tree):
        out.append(in_tree)
    found = ctypes.util.find_library("mmdec")
    if found:
        out.append(found)
    return out


def load_library(path=None):
    """Loads libmmdec (path, else the search above) once; returns the ctypes.CDLL."""
    global _lib
    with _lib_lock:
        if _lib is not None and path is None:
            return _lib
        candidates = [os.fspath(path)] if path is not None else _candidates()
        if not candidates:
            raise OSError("morphmap: libmmdec not found: set MORPHMAP_LIBMMDEC to the path of libmmdec.so "
                          "(e.g. build/lib/libmmdec.so) or install the library")
        lib = ctypes.CDLL(candidates[0])
        for name, (restype, argtypes) in _PROTOTYPES.items():
            fn = getattr(lib, name)
            fn.restype = restype
            fn.argtypes = argtypes
        _lib = lib
        return lib


def library_version():
    """mmdec_version(): the loaded library's version string, e.g. '0.2.0'."""
    return load_library().mmdec_version().decode()


# ---------------------------------------------------------------------------


class Error(Exception):
    """A stream libmmdec refuses (at open, or a frame it cannot decode).

    message: mmdec_last_error()'s text (e.g. "FACE #0 at offset 479: names
    node 5, which does not exist"); path: the file; code: the negative errno
    value; frame: the frame index, or None.
    """

    def __init__(self, message, path=None, code=None, frame=None):
        self.message = message
        self.path = path
        self.code = code
        self.frame = frame
        where = [] if path is None else [os.fspath(path)]
        if frame is not None:
            where.append(f"frame {frame}")
        super().__init__(": ".join(where + [message]))


@dataclasses.dataclass(frozen=True)
class ViewPlace:
    """Where Stream.view placed a camera: the face, its weights t and t2 (of
    sources 1 and 2), the distance from the camera to the face's nearest point."""

    face_id: int
    t: float
    t2: float
    distance: float


@dataclasses.dataclass(frozen=True)
class StreamInfo:
    width: int
    height: int
    frame_count: int
    frame_rate: fractions.Fraction  # frames per second
    node_count: int
    face_count: int
    version: tuple  # (major, minor) of the stream's format
    has_alpha: bool  # a sprite (spec.md 5.8)


@dataclasses.dataclass(frozen=True)
class FrameInfo:
    kind: str  # 'node' or 'face'
    ref_id: int  # node id or face id
    t: float  # face frames: interpolation parameter in [0, 1] (exact: t_units / 65536)
    t_units: int  # the same in 1/65536, as coded


def _t_units(t, name="t"):
    """t in [0, 1] -> round(t * 65536) (halves up, as mmdec --t)."""
    t = float(t)
    if not (0.0 <= t <= 1.0):  # also NaN
        raise ValueError(f"{name} = {t!r} is outside [0, 1]")
    x = t * T_ONE  # exact: a power of two
    r = math.floor(x)
    return int(r + 1 if x - r >= 0.5 else r)


def _copy_rows(address, stride, width, height, channels):
    """The height x width x channels pixels of a picture at `address`, rows
    `stride` bytes apart (only the first width * channels bytes of each row
    are read), as a new contiguous array."""
    row = width * channels
    if stride < row:
        raise ValueError(f"picture stride {stride} is below {row} bytes")
    size = stride * (height - 1) + row
    raw = np.ctypeslib.as_array((c_uint8 * size).from_address(address))
    rows = np.lib.stride_tricks.as_strided(raw, shape=(height, row), strides=(stride, 1))
    return rows.reshape(height, width, channels).copy()  # a view of the picture -> an owned array


def _u32(value, name):
    value = operator.index(value)
    if not 0 <= value <= 0xFFFFFFFF:
        raise ValueError(f"{name} = {value} is not a 32-bit unsigned id")
    return value


class Stream:
    """A whole stream opened with morphmap.open(); a sequence of frames.

    A Stream serialises its own calls (a libmmdec context is used by one
    thread at a time); libmmdec runs without the GIL, so distinct Streams
    decode in parallel from Python threads.
    """

    def __init__(self, path, *, alpha=False, threads=0, max_pixels=0):
        self._ctx = _Ctx()
        self._lock = threading.Lock()
        self.path = path
        with builtins.open(path, "rb") as f:  # FileNotFoundError, IsADirectoryError, ...
            data = f.read()
        self._lib = load_library()
        s = MmdecSettings()
        self._lib.mmdec_default_settings(ctypes.byref(s))
        s.n_threads = operator.index(threads)
        s.max_pixels = operator.index(max_pixels)
        s.output_alpha = 1 if alpha else 0
        r = self._lib.mmdec_open(ctypes.byref(self._ctx), data, len(data), ctypes.byref(s))
        if r < 0:
            message = self._message(r)
            self._lib.mmdec_close(ctypes.byref(self._ctx))
            raise Error(message, path, r)
        i = MmdecStreamInfo()
        self._check(self._lib.mmdec_get_info(self._ctx, ctypes.byref(i)))
        self.info = StreamInfo(
            width=i.width,
            height=i.height,
            frame_count=i.frame_count,
            frame_rate=fractions.Fraction(i.frame_rate_num, i.frame_rate_den) if i.frame_rate_den else None,
            node_count=i.node_count,
            face_count=i.face_count,
            version=(i.version_major, i.version_minor),
            has_alpha=bool(i.has_alpha),
        )
        # Pictures are RGBA32 only for a stream with alpha opened with alpha=True.
        self.alpha = bool(alpha) and self.info.has_alpha

    # -- errors

    def _message(self, code):
        if self._ctx:
            m = self._lib.mmdec_last_error(self._ctx)
            if m:
                return m.decode("utf-8", "replace")
        return self._lib.mmdec_error_string(code).decode("utf-8", "replace")

    def _check(self, r, frame=None):
        if r < 0:
            if r == -errno.ENOMEM:
                raise MemoryError(self._message(r))
            raise Error(self._message(r), self.path, r, frame)
        return r

    def _live(self):
        if not self._ctx:
            raise ValueError(f"{os.fspath(self.path)}: the stream is closed")

    # -- pictures

    def _picture(self, call, frame=None):
        """Runs call(MmdecPicture*), copies the rows out, always unrefs."""
        p = MmdecPicture()
        with self._lock:
            self._live()
            self._check(call(ctypes.byref(p)), frame)
        try:
            channels = 4 if p.format == MMDEC_PIXEL_RGBA32 else 3
            return _copy_rows(p.data, p.stride, p.width, p.height, channels)
        finally:
            self._lib.mmdec_picture_unref(ctypes.byref(p))

    def __len__(self):
        return self.info.frame_count

    def _index(self, i):
        i = operator.index(i)
        n = self.info.frame_count
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError(f"frame index out of range (the stream has {n} frames)")
        return i

    def __getitem__(self, key):
        """stream[i]: frame i (negative from the end) as a height x width x 3
        (x 4 with alpha) uint8 array; stream[a:b:c]: a list of them."""
        if isinstance(key, slice):
            return [self[i] for i in range(*key.indices(len(self)))]
        i = self._index(key)
        return self._picture(lambda p: self._lib.mmdec_decode_frame(self._ctx, i, p), frame=i)

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    def frame_info(self, i):
        """The frame record of frame i: kind 'node' or 'face', ref_id, t."""
        i = self._index(i)
        fi = MmdecFrameInfo()
        with self._lock:
            self._live()
            self._check(self._lib.mmdec_get_frame_info(self._ctx, i, ctypes.byref(fi)), i)
        kind = {MMDEC_FRAME_NODE: "node", MMDEC_FRAME_FACE: "face"}.get(fi.kind, str(fi.kind))
        return FrameInfo(kind=kind, ref_id=fi.ref_id, t=fi.t / T_ONE, t_units=fi.t)

    def synthesize(self, face_id, t, t2=0.0):
        """The view of face `face_id` at t in [0, 1] (rounded to 1/65536), and
        for a three-source face t2 (the weight of source 2; t + t2 <= 1), as
        mmdec_synthesize(_at): no hole patch, parameters blended from the
        face's endpoints; not necessarily a coded frame."""
        face_id = _u32(face_id, "face_id")
        units, units2 = _t_units(t), _t_units(t2, "t2")
        return self._picture(lambda p: self._lib.mmdec_synthesize_at(self._ctx, face_id, units, units2, p))

    def view(self, camera, with_place=False):
        """The view of any camera (mmdec_synthesize_camera, docs/api.md):
        `camera` has fx, fy, cx, cy (pixels of the stream's size) and a rigid
        4x4 or 3x4 cam_to_world in OpenGL axes (morphmap.Camera, or a dict with
        those keys, as transforms.json's frames). The face whose nodes come
        nearest serves it, with params computed for the camera itself. With
        with_place: (image, ViewPlace(face_id, t, t2, distance))."""
        get = camera.get if isinstance(camera, dict) else lambda k: getattr(camera, k)
        c = MmdecCamera()
        try:
            c.fx, c.fy, c.cx, c.cy = (float(get(k)) for k in ("fx", "fy", "cx", "cy"))
            pose = [[float(v) for v in row] for row in get("cam_to_world")]
        except (TypeError, ValueError, KeyError, AttributeError) as e:
            raise Error(f"not a camera: {e}", self.path, -errno.EINVAL) from None
        if len(pose) not in (3, 4) or any(len(row) != 4 for row in pose[:3]):
            raise Error("cam_to_world must be 4x4 or 3x4", self.path, -errno.EINVAL)
        for r in range(3):
            for k in range(4):
                c.cam_to_world[4 * r + k] = pose[r][k]
        place = MmdecViewPlace()
        image = self._picture(
            lambda p: self._lib.mmdec_synthesize_camera(self._ctx, ctypes.byref(c), p, ctypes.byref(place)))
        if not with_place:
            return image
        return image, ViewPlace(place.face_id, place.t / T_ONE, place.t2 / T_ONE, place.distance)

    def motion_extent(self, face_id, t0, t1):
        """The longest path in pixels any block of the face travels from t0 to t1 (in [0, 1])."""
        face_id = _u32(face_id, "face_id")
        u0, u1 = _t_units(t0, "t0"), _t_units(t1, "t1")
        px = c_double()
        with self._lock:
            self._live()
            self._check(self._lib.mmdec_motion_extent(self._ctx, face_id, u0, u1, ctypes.byref(px)))
        return px.value

    # -- lifetime

    def close(self):
        with self._lock:
            if self._ctx:
                self._lib.mmdec_close(ctypes.byref(self._ctx))
                self._ctx = _Ctx()

    @property
    def closed(self):
        return not self._ctx

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        if getattr(self, "_ctx", None):
            self.close()

    def __repr__(self):
        i = getattr(self, "info", None)
        if i is None:
            return f"<morphmap.Stream {os.fspath(self.path)!r}>"
        return (f"<morphmap.Stream {os.fspath(self.path)!r} {i.width}x{i.height}, {i.frame_count} frames"
                f"{', alpha' if i.has_alpha else ''}{', closed' if self.closed else ''}>")


def open(path, *, alpha=False, threads=0, max_pixels=0):  # noqa: A001 (as io.open, gzip.open)
    """Opens the stream at `path` whole (random access).

    alpha: RGBA pictures (height x width x 4) for a stream with alpha
    (MmdecSettings.output_alpha); without it, or for a stream without alpha,
    RGB. threads: decoder threads (0: the library decides; never changes the
    output). max_pixels: refuse larger frames (0: only the spec's limits).
    Raises FileNotFoundError (and other OSErrors) for the file, morphmap.Error
    for a stream the library refuses.
    """
    return Stream(path, alpha=alpha, threads=threads, max_pixels=max_pixels)


# The encoder (libmmenc); after Error, which it raises.
from ._encoder import Camera, EncodeStats, encode, encoder_version, load_encoder_library  # noqa: E402

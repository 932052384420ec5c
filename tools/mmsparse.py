#!/usr/bin/python3
# mmsparse: render less (issue 18). One command for the whole loop: a cheap
# depth pass of every frame, a plan naming the keyframes, the keyframes
# rendered in full, a first encode that names the pixels morphing cannot make,
# those pixels rendered, and the final encode sending them. Then a report.
# Python 3 standard library only. CMake copies it to build/bin/mmsparse.
"""Render less: keyframes in full, then only the pixels morphing cannot make."""

import argparse
import datetime
import errno
import fcntl
import hashlib
import json
import os
import re
import shlex
import shutil
import signal
import struct
import subprocess
import sys
import threading
import time
import uuid
import zlib

STEPS = 8
PROG = "mmsparse"

HELP = """\
Renders a camera move in a fraction of the time a full render takes, and encodes it
(issue 18; paper 4.1 and 4.5). Steps, each of which writes into the work directory WORK:

  1. depth pass   renderer --depth-only: every frame's depth, no colour (WORK/depth)
  2. plan         mmplan WORK/depth/transforms.json: the keyframes (WORK/plan.json);
                  or --keyframes LIST
  3. keyframes    renderer --only-frames LIST: the keyframes in full (WORK/keys)
  4. merge        WORK/input/transforms.json: every frame's camera and depth, colour of the
                  keyframes only
  5. first encode mmenc --keyframes LIST --write-masks WORK/masks: per in-between a PNG of
                  the pixels morphing cannot make (holes; keyframes that disagree), plus
                  masks.json; --user-masks are OR'ed in
  6. pixels       renderer --pixels WORK/masks: those pixels only (WORK/pixels, RGBA)
  7. final encode the same mmenc with --sent-pixels WORK/pixels/images -> OUTPUT
                  (and --stats WORK/stats.json)
  8. report       frames and pixels rendered, rays and render seconds by pass, bytes, and
                  with --compare (renders every frame in full into WORK/full, timed) or
                  --reference DIR: PSNR against the full render (mmdec --psnr) and the
                  same figures for plain mmenc on the full render. WORK/report.json

Progress goes to stderr, each tool's output to WORK/logs/. Resumable: run the same command
again with the same WORK and the steps already done are skipped (WORK/step_N.done records
each step's command; a step whose command or inputs changed, or whose outputs are missing,
is redone, and so is everything after it). Renders go in jobs of --chunk frames, so an
interrupted render resumes at the first job not finished. Inputs (--user-masks,
--reference) are only read.
"""

EPILOG = """\
renderers:
  mmscene   the built-in museum scene (BIN/mmscene): --path, --frames, --size,
            --supersample, --glossy, --sky; --mmscene-args "..." adds options to every call
  blender   the repository's generated test scene, scripts/blender/render_scene.py under
            `blender -b --factory-startup -P SCRIPT -- --out DIR ...` (Cycles for colour, a
            cheap engine for the depth pass); --path arc|crane|still, --frames, --size, and
            the script's other options with --blender-args "--samples 16". A user's own
            .blend (--renderer blender FILE.blend) is not supported: the script builds its
            scene itself.

examples:
  mmsparse --path walk --frames 48 --size 320x180 --supersample 3 --compare -o walk.mmv
  mmsparse --path orbit --frames 96 --glossy --exact --mmenc-args "--quality 80" -o orbit.mmv
  mmsparse --renderer blender --frames 96 --size 320x240 --blender-args "--samples 32" -o b.mmv
"""


# ---------------------------------------------------------------------------
# Errors and messages


class StepError(Exception):
    """A step failed: names the step, the command and its stderr's tail."""

    def __init__(self, step, message, command=None, tail=None):
        super().__init__(message)
        self.step = step
        self.command = command
        self.tail = tail

    def describe(self):
        lines = ["%s: %s failed: %s" % (PROG, self.step, self)]
        if self.command:
            lines.append("  command: " + " ".join(shlex.quote(str(a)) for a in self.command))
        if self.tail:
            lines.append("  its output ends with:")
            lines.extend("    " + line for line in self.tail.rstrip("\n").split("\n"))
        return "\n".join(lines)


class Interrupted(Exception):
    pass


def say(message):
    print(message, file=sys.stderr, flush=True)


def tail_of(text, lines=20):
    parts = text.rstrip("\n").split("\n")
    return "\n".join(parts[-lines:])


# ---------------------------------------------------------------------------
# Files


def write_text_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def write_json_atomic(path, doc):
    write_text_atomic(path, json.dumps(doc, indent=1, allow_nan=False) + "\n")


def read_json(path):
    with open(path) as f:
        return json.load(f)


def remove(path):
    if os.path.islink(path) or os.path.isfile(path):
        os.remove(path)
    elif os.path.isdir(path):
        shutil.rmtree(path)


def link_or_copy(src, dst):
    os.makedirs(os.path.dirname(dst), exist_ok=True)
    try:
        os.link(src, dst)
    except OSError:
        shutil.copy2(src, dst)


def signature(path):
    """What a finished output looks like: files by size and mtime, directories by theirs."""
    if os.path.isfile(path):
        st = os.stat(path)
        return [st.st_size, st.st_mtime_ns]
    if os.path.isdir(path):
        h = hashlib.sha256()
        for root, dirs, files in os.walk(path):
            dirs.sort()
            for name in sorted(files):
                p = os.path.join(root, name)
                st = os.stat(p)
                h.update(("%s %d %d\n" % (os.path.relpath(p, path), st.st_size, st.st_mtime_ns)).encode())
        return "dir:" + h.hexdigest()
    return None


def frame_file(i, ext="png"):
    return "frame_%05d.%s" % (i, ext)


def format_list(frames, ranges=True):
    """0,1,2,3,9 -> 0-3,9 (the form mmscene --only-frames and mmenc --keyframes read)."""
    runs = []
    for f in sorted(frames):
        if ranges and runs and f == runs[-1][1] + 1:
            runs[-1][1] = f
        else:
            runs.append([f, f])
    out = []
    for a, b in runs:
        out.extend([str(a)] if a == b else [str(a), str(b)] if b == a + 1 else ["%d-%d" % (a, b)])
    return ",".join(out)


def parse_list(text, count, option):
    frames = set()
    for part in text.split(","):
        m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", part)
        if not m:
            raise ValueError("%s '%s': '%s' is not N or A-B" % (option, text, part))
        a = int(m.group(1))
        b = int(m.group(2)) if m.group(2) else a
        if b < a or b >= count:
            raise ValueError("%s '%s': '%s' is not inside 0-%d" % (option, text, part, count - 1))
        frames.update(range(a, b + 1))
    return sorted(frames)


# ---------------------------------------------------------------------------
# PNG (8- and 16-bit, not interlaced): enough for masks.


def read_png_channel0(path):
    """(width, height, bytearray of the first channel, one byte per pixel)."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("%s is not a PNG" % path)
    pos, idat, palette = 8, [], None
    width = height = depth = ctype = None
    while pos + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if interlace:
                raise ValueError("%s: interlaced PNGs are not read" % path)
        elif kind == b"PLTE":
            palette = body
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    channels = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}.get(ctype)
    if channels is None or depth not in (1, 2, 4, 8, 16) or (depth < 8 and ctype not in (0, 3)):
        raise ValueError("%s: PNG colour type %s, bit depth %s is not read" % (path, ctype, depth))
    raw = zlib.decompress(b"".join(idat))
    bpp = max(1, channels * depth // 8)
    stride = (width * channels * depth + 7) // 8
    out = bytearray(width * height)
    prev = bytearray(stride)
    pos = 0
    for y in range(height):
        ftype = raw[pos]
        row = bytearray(raw[pos + 1:pos + 1 + stride])
        pos += 1 + stride
        if ftype == 1:
            for x in range(bpp, stride):
                row[x] = (row[x] + row[x - bpp]) & 255
        elif ftype == 2:
            for x in range(stride):
                row[x] = (row[x] + prev[x]) & 255
        elif ftype == 3:
            for x in range(stride):
                left = row[x - bpp] if x >= bpp else 0
                row[x] = (row[x] + ((left + prev[x]) >> 1)) & 255
        elif ftype == 4:
            for x in range(stride):
                a = row[x - bpp] if x >= bpp else 0
                b = prev[x]
                c = prev[x - bpp] if x >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                row[x] = (row[x] + pr) & 255
        elif ftype != 0:
            raise ValueError("%s: bad PNG filter %d" % (path, ftype))
        prev = row
        base = y * width
        if depth >= 8:
            step = channels * depth // 8
            out[base:base + width] = row[0:width * step:step]
        else:
            per = 8 // depth
            mask = (1 << depth) - 1
            for x in range(width):
                v = (row[x // per] >> (8 - depth * (x % per + 1))) & mask
                out[base + x] = v * 255 // mask if ctype == 0 else v
    if ctype == 3:
        if palette is None:
            raise ValueError("%s: palette PNG without PLTE" % path)
        out = bytearray(palette[3 * v] if 3 * v < len(palette) else 0 for v in out)
    return width, height, out


def write_png_rgb_mask(path, width, height, on):
    """An 8-bit RGB PNG, 255 where on[p] (the form mmenc --write-masks writes)."""
    rows = bytearray()
    for y in range(height):
        rows.append(0)
        for x in range(width):
            rows.extend(b"\xff\xff\xff" if on[y * width + x] else b"\x00\x00\x00")

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(bytes(rows), 6)) + chunk(b"IEND", b"")
    with open(path + ".tmp", "wb") as f:
        f.write(png)
    os.replace(path + ".tmp", path)


# ---------------------------------------------------------------------------
# Render logs (DIR/render_log.json: {frames: [{frame, pass, pixels, rays, seconds}], totals})


def merge_render_logs(docs, generator):
    entries = {}
    for doc in docs:
        for e in doc.get("frames", []):
            entries[(int(e["frame"]), str(e.get("pass", "full")))] = e
    frames, by_pass = [], {}
    tot = {"frames": 0, "pixels": 0, "rays": 0, "seconds": 0.0}
    for key in sorted(entries):
        e = entries[key]
        b = by_pass.setdefault(key[1], {"frames": 0, "pixels": 0, "rays": 0, "seconds": 0.0})
        for t in (b, tot):
            t["frames"] += 1
            t["pixels"] += int(e.get("pixels", 0))
            t["rays"] += int(e.get("rays", 0))
            t["seconds"] += float(e.get("seconds", 0.0))
        frames.append(e)
    for t in list(by_pass.values()) + [tot]:
        t["seconds"] = round(t["seconds"], 6)
    tot["by_pass"] = by_pass
    return {"generator": generator, "frames": frames, "totals": tot}


def log_totals(doc):
    """{frames, pixels, rays, seconds} of a render log (computed from its frames)."""
    t = {"frames": 0, "pixels": 0, "rays": 0, "seconds": 0.0}
    for e in doc.get("frames", []):
        t["frames"] += 1
        t["pixels"] += int(e.get("pixels", 0))
        t["rays"] += int(e.get("rays", 0))
        t["seconds"] += float(e.get("seconds", 0.0))
    return t


# ---------------------------------------------------------------------------
# Renderers: the command of one render job into DIR.


def depth_pass_size(args, default):
    """The depth pass's WxH: the frame size divided by --depth-scale (the
    planner needs no more; same field of view, so the same cameras)."""
    w, h = (int(v) for v in (args.size or default).split("x"))
    s = args.depth_scale
    return "%dx%d" % (max(1, w // s), max(1, h // s))


class Mmscene:
    name = "mmscene"
    env = None
    default_size = "640x360"

    def __init__(self, args, bin_dir):
        self.exe = os.path.join(bin_dir, "mmscene")
        if not os.access(self.exe, os.X_OK):
            raise SystemExit("%s: the renderer mmscene is not at %s (build it, or give --bin DIR)" % (PROG, self.exe))
        base = [self.exe, "--path", args.path or "orbit"]
        if args.frames is not None:
            base += ["--frames", str(args.frames)]
        if args.supersample is not None:
            base += ["--supersample", str(args.supersample)]
        if args.glossy:
            base.append("--glossy")
        if args.sky:
            base.append("--sky")
        self.base = base + shlex.split(args.mmscene_args or "")
        self.depth_base = self.base + ["--size", depth_pass_size(args, self.default_size)]
        if args.size:  # mmscene takes one --size
            self.base = self.base + ["--size", args.size]

    def depth(self, out, frames=None):
        cmd = self.depth_base + ["--depth-only"]
        if frames is not None:
            cmd += ["--only-frames", format_list(frames)]
        return cmd + ["-o", out]

    def full(self, out, frames):
        return self.base + ["--only-frames", format_list(frames), "-o", out]

    def pixels(self, out, mask_dir):
        return self.base + ["--pixels", mask_dir, "-o", out]


class Blender:
    name = "blender"
    default_size = "320x240"

    def __init__(self, args, bin_dir):
        if args.blend:
            raise SystemExit(
                "%s: --renderer blender %s: a user .blend is not supported; the repository's script "
                "generates its scene (use --renderer blender with --blender-args for its options)" % (PROG, args.blend))
        for opt, given in (("--supersample", args.supersample is not None), ("--glossy", args.glossy),
                           ("--sky", args.sky), ("--mmscene-args", bool(args.mmscene_args))):
            if given:
                raise SystemExit("%s: %s is an option of the mmscene renderer, not of blender" % (PROG, opt))
        exe = shutil.which(args.blender)
        if not exe:
            raise SystemExit("%s: the renderer blender is not installed ('%s' not found; Debian: apt-get install "
                             "blender, or give --blender PATH)" % (PROG, args.blender))
        script = args.blender_script
        if not script:
            here = os.path.dirname(os.path.realpath(__file__))
            for cand in (os.path.join(here, "..", "..", "scripts", "blender", "render_scene.py"),
                         os.path.join(here, "..", "scripts", "blender", "render_scene.py"),
                         os.path.join(here, "..", "share", "morph-map", "blender", "render_scene.py")):
                if os.path.isfile(cand):
                    script = os.path.normpath(cand)
                    break
        if not script or not os.path.isfile(script):
            raise SystemExit("%s: the Blender script render_scene.py is not found (give --blender-script "
                             "scripts/blender/render_scene.py)" % PROG)
        # A script error is Blender's exit status 1 (by default Blender exits 0).
        self.head = [exe, "-b", "--factory-startup", "--python-exit-code", "1", "-P", script, "--"]
        # Blender's own Python takes its home from the first python3 on PATH: a
        # Python other than the system's (pyenv, a venv) running this script put
        # its bin first, and Blender would then miss the system's modules (numpy).
        self.env = None
        if os.path.realpath(sys.prefix) != "/usr":
            own = os.path.realpath(sys.prefix) + os.sep
            path = [d for d in os.environ.get("PATH", "").split(os.pathsep)
                    if not (os.path.realpath(d) + os.sep).startswith(own) and ".pyenv" not in d]
            self.env = dict(os.environ, PATH=os.pathsep.join(path))
        opts = []
        if args.path:
            opts += ["--path", args.path]
        if args.frames is not None:
            opts += ["--frames", str(args.frames)]
        if args.size:
            opts += ["--size", args.size]
        self.opts = opts + shlex.split(args.blender_args or "")
        self.depth_size = depth_pass_size(args, self.default_size)

    def _cmd(self, out, extra):
        return self.head + ["--out", out] + self.opts + extra

    def depth(self, out, frames=None):
        # The last --size wins (argparse), so the depth pass's replaces the frames'.
        return self._cmd(out, ["--depth-only", "--size", self.depth_size] +
                         (["--only-frames", format_list(frames)] if frames is not None else []))

    def full(self, out, frames):
        return self._cmd(out, ["--only-frames", format_list(frames)])

    def pixels(self, out, mask_dir):
        return self._cmd(out, ["--pixels", mask_dir])


# ---------------------------------------------------------------------------
# The pipeline


def key_of(material):
    return hashlib.sha256(json.dumps(material, sort_keys=True, default=str).encode()).hexdigest()


class Pipeline:
    def __init__(self, args, work, renderer, bin_dir):
        self.args = args
        self.work = work
        self.renderer = renderer
        self.bin = bin_dir
        self.logs = os.path.join(work, "logs")
        os.makedirs(self.logs, exist_ok=True)
        self.step_label = ""
        self.skipped = []
        self.ran = []
        self.current = None
        self.step_seconds = {}

    def w(self, *parts):
        return os.path.join(self.work, *parts)

    def tool(self, name):
        exe = os.path.join(self.bin, name)
        if not os.access(exe, os.X_OK):
            raise StepError(self.step_label, "%s is not at %s (build it, or give --bin DIR)" % (name, exe))
        return exe

    # Runs a command, its stdout and stderr into WORK/logs/LOG.{out,err}.
    def run(self, cmd, log, env=None):
        out_path, err_path = os.path.join(self.logs, log + ".out"), os.path.join(self.logs, log + ".err")
        with open(out_path, "wb") as out_f, open(err_path, "wb") as err_f:
            stamp = ("# %s\n# %s\n" % (datetime.datetime.now().isoformat(timespec="seconds"),
                                       " ".join(shlex.quote(str(a)) for a in cmd))).encode()
            err_f.write(stamp)
            try:
                proc = subprocess.Popen([str(a) for a in cmd], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                        stdin=subprocess.DEVNULL, env=env)
            except OSError as e:
                raise StepError(self.step_label, "cannot run %s: %s" % (cmd[0], e.strerror), cmd)
            self.current = proc
            captured = {"out": bytearray(), "err": bytearray()}

            def pump(stream, f, key):
                for chunk in iter(lambda: stream.read1(65536), b""):
                    f.write(chunk)
                    f.flush()
                    captured[key] += chunk
                    if len(captured[key]) > 1 << 20:
                        del captured[key][:len(captured[key]) - (1 << 19)]
                    if self.args.verbose:
                        sys.stderr.buffer.write(chunk)
                        sys.stderr.flush()

            threads = [threading.Thread(target=pump, args=(proc.stdout, out_f, "out"), daemon=True),
                       threading.Thread(target=pump, args=(proc.stderr, err_f, "err"), daemon=True)]
            for t in threads:
                t.start()
            try:
                rc = proc.wait()
            except BaseException:
                proc.terminate()
                try:
                    proc.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    proc.kill()
                    proc.wait()
                raise
            finally:
                for t in threads:
                    t.join(timeout=10)
                self.current = None
        if rc != 0:
            err = captured["err"].decode(errors="replace")
            text = err if err.strip() else captured["out"].decode(errors="replace")
            how = "exit status %d" % rc if rc > 0 else "killed by signal %d" % -rc
            raise StepError(self.step_label, "%s (%s; logs: %s)" % (how, os.path.basename(cmd[0]), err_path), cmd,
                            tail_of(text))
        return captured["out"].decode(errors="replace")

    # A stamped step: skipped when WORK/NAME.done has the same key and its
    # outputs are as it left them. Returns the step's token (changes whenever
    # the step is redone; later steps' keys include it).
    def step(self, stamp, label, material, deps, outputs, fn, skipped_note=None):
        self.step_label = label
        key = key_of({"material": material, "deps": deps})
        path = self.w(stamp + ".done")
        try:
            done = read_json(path)
        except (OSError, ValueError):
            done = None
        if done and done.get("key") == key and all(
                signature(p) == s for p, s in done.get("outputs", {}).items()):
            note = skipped_note(done) if skipped_note else ""
            say("%s: skipped (done before: %s)%s" % (label, path, note))
            self.skipped.append(stamp)
            self.step_seconds[stamp] = done.get("seconds", 0.0)
            return done["token"]
        if os.path.exists(path):
            os.remove(path)
        t0 = time.monotonic()
        info = fn() or {}
        seconds = round(time.monotonic() - t0, 3)
        token = uuid.uuid4().hex
        write_json_atomic(path, {"step": label, "key": key, "token": token, "command": material,
                                 "finished": datetime.datetime.now().isoformat(timespec="seconds"),
                                 "seconds": seconds, "outputs": {p: signature(p) for p in outputs},
                                 "info": info})
        self.ran.append(stamp)
        self.step_seconds[stamp] = seconds
        return token

    # Renders `frames` in jobs of --chunk frames into DIR (one job when chunk
    # is None), each job into DIR.parts/part_NNN, then joins the jobs into DIR:
    # transforms.json, images/, depth/, render_log.json.
    def render(self, dest, what, frames, key, chunk, mask_dir=None):
        parts_dir = dest + ".parts"
        os.makedirs(parts_dir, exist_ok=True)
        size = chunk if chunk else max(1, len(frames))
        jobs = [frames[i:i + size] for i in range(0, len(frames), size)] or [[]]
        parts = []
        for j, job in enumerate(jobs):
            part = os.path.join(parts_dir, "part_%03d" % j)
            tmp = part + ".tmp"
            if what == "pixels":
                masks = part + ".masks"
                remove(masks)
                os.makedirs(masks)
                for f in job:
                    link_or_copy(os.path.join(mask_dir, frame_file(f)), os.path.join(masks, frame_file(f)))
                cmd = self.renderer.pixels(tmp, masks)
            elif what == "depth":
                cmd = self.renderer.depth(tmp, None if chunk is None else job)
            else:
                cmd = self.renderer.full(tmp, job)
            job_key = key_of({"step": key, "cmd": cmd})
            stamp = part + ".done"
            try:
                ok = read_json(stamp).get("key") == job_key and os.path.isdir(part)
            except (OSError, ValueError):
                ok = False
            desc = "frames %s" % format_list(job) if job else "no frames"
            if ok:
                say("%s:   job %d/%d (%s): done before" % (self.step_label, j + 1, len(jobs), desc))
            else:
                if len(jobs) > 1:
                    say("%s:   job %d/%d (%s) ..." % (self.step_label, j + 1, len(jobs), desc))
                remove(stamp)
                remove(part)
                remove(tmp)
                out = self.run(cmd, "%s_%03d" % (os.path.basename(dest), j), env=self.renderer.env)
                if not os.path.isfile(os.path.join(tmp, "transforms.json")):
                    raise StepError(self.step_label, "the renderer wrote no transforms.json", cmd, tail_of(out))
                os.replace(tmp, part)
                write_json_atomic(stamp, {"key": job_key, "command": cmd})
            parts.append(part)
        join_parts(parts, dest, self.renderer.name)
        remove(parts_dir)


def join_parts(parts, dest, generator):
    tmp = dest + ".tmp"
    remove(tmp)
    os.makedirs(tmp)
    docs = [read_json(os.path.join(p, "transforms.json")) for p in parts]
    doc = docs[0]
    frames = [dict(e) for e in doc["frames"]]
    for e in frames:
        e.pop("file_path", None)
        e.pop("depth_file_path", None)
    rendered, rays = 0, 0
    for part, d in zip(parts, docs):
        if len(d["frames"]) != len(frames):
            raise StepError("joining renders", "%s/transforms.json has %d frames, %s/transforms.json %d" % (
                part, len(d["frames"]), parts[0], len(frames)))
        for i, e in enumerate(d["frames"]):
            for k in ("file_path", "depth_file_path"):
                if k in e:
                    rel = os.path.normpath(e[k])
                    src = os.path.join(part, rel)
                    if not os.path.exists(src) and os.path.exists(src + ".png"):
                        src, rel = src + ".png", rel + ".png"
                    link_or_copy(src, os.path.join(tmp, rel))
                    frames[i][k] = rel
            if "file_path" in e or "depth_file_path" in e:
                rendered += 1
        rays += int(d.get("mm_scene", {}).get("rays", 0) or 0)
    doc["frames"] = frames
    if isinstance(doc.get("mm_scene"), dict):
        if "frames_rendered" in doc["mm_scene"]:
            doc["mm_scene"]["frames_rendered"] = rendered
        if "rays" in doc["mm_scene"]:
            doc["mm_scene"]["rays"] = rays
    with open(os.path.join(tmp, "transforms.json"), "w") as f:
        json.dump(doc, f, indent=2)
        f.write("\n")
    logs = []
    for p in parts:
        lp = os.path.join(p, "render_log.json")
        if os.path.isfile(lp):
            logs.append(read_json(lp))
    with open(os.path.join(tmp, "render_log.json"), "w") as f:
        json.dump(merge_render_logs(logs, generator), f, indent=1)
        f.write("\n")
    remove(dest)
    os.replace(tmp, dest)


# ---------------------------------------------------------------------------
# Steps


def run_pipeline(args, work, output, renderer, bin_dir):
    p = Pipeline(args, work, renderer, bin_dir)
    mmenc_extra = shlex.split(args.mmenc_args or "")
    label = lambda n, name: "[%d/%d] %s" % (n, STEPS, name)

    # 1. The depth pass.
    depth_dir = p.w("depth")
    lbl = label(1, "depth pass")

    def depth():
        say("%s: rendering every frame's depth (%s --depth-only) ..." % (lbl, renderer.name))
        p.render(depth_dir, "depth", [], t1_key, None)
        if not os.path.isfile(os.path.join(depth_dir, "transforms.json")):
            raise StepError(lbl, "no %s/transforms.json" % depth_dir)

    t1_key = {"renderer": renderer.depth("DIR")}
    t1 = p.step("step_1", lbl, t1_key, [], [depth_dir], depth)
    ddoc = read_json(os.path.join(depth_dir, "transforms.json"))
    n = len(ddoc["frames"])
    # The frames' size; the depth pass's is that over --depth-scale.
    width, height = (int(v) for v in (args.size or renderer.default_size).split("x"))
    if n < 2:
        raise StepError(lbl, "%d frame: nothing to morph" % n)
    missing = [i for i, e in enumerate(ddoc["frames"]) if "depth_file_path" not in e]
    if missing:
        raise StepError(lbl, "frames without depth in %s/transforms.json: %s" % (depth_dir, format_list(missing)))

    # 2. The plan.
    plan_path = p.w("plan.json")
    lbl = label(2, "plan")
    if args.keyframes:
        try:
            given = parse_list(args.keyframes, n, "--keyframes")
        except ValueError as e:
            raise StepError(lbl, str(e))
        if given[0] != 0 or given[-1] != n - 1:
            raise StepError(lbl, "--keyframes must hold the first and last frames, 0 and %d" % (n - 1))
        plan_cmd = ["--keyframes", format_list(given, ranges=False)]
    else:
        plan_cmd = [p.tool("mmplan"), os.path.join(depth_dir, "transforms.json"), "-o", plan_path + ".partial"]
        if args.max_keyint:
            plan_cmd += ["--max-keyint", str(args.max_keyint)]
        plan_cmd += shlex.split(args.mmplan_args or "")

    def plan():
        if args.keyframes:
            say("%s: keyframes given (--keyframes) ..." % lbl)
            write_json_atomic(plan_path, {"keyframes": given, "source": "--keyframes"})
            return
        say("%s: choosing the keyframes from cameras and depth (mmplan) ..." % lbl)
        remove(plan_path + ".partial")
        p.run(plan_cmd, "mmplan")
        try:
            doc = read_json(plan_path + ".partial")
            keys = [int(k) for k in doc["keyframes"]]
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise StepError(lbl, "mmplan's %s.partial has no keyframes list (%s)" % (plan_path, e), plan_cmd)
        if not keys or keys != sorted(set(keys)) or keys[0] != 0 or keys[-1] != n - 1:
            raise StepError(lbl, "mmplan's keyframes %s are not increasing from 0 to %d" % (keys, n - 1), plan_cmd)
        os.replace(plan_path + ".partial", plan_path)

    t2 = p.step("step_2", lbl, plan_cmd, [t1], [plan_path], plan)
    plan_doc = read_json(plan_path)
    keys = [int(k) for k in plan_doc["keyframes"]]
    say("%s: %d keyframes of %d frames: %s" % (lbl, len(keys), n, format_list(keys, ranges=False)))

    # 3. The keyframes in full.
    keys_dir = p.w("keys")
    lbl = label(3, "keyframes")

    def render_keys():
        say("%s: rendering %d keyframes in full ..." % (lbl, len(keys)))
        p.render(keys_dir, "full", keys, t3_key, args.chunk)

    t3_key = {"renderer": renderer.full("DIR", []), "frames": keys}
    t3 = p.step("step_3", lbl, t3_key, [t2], [keys_dir], render_keys)

    # 4. Merge.
    input_dir = p.w("input")
    input_json = os.path.join(input_dir, "transforms.json")
    lbl = label(4, "merge")

    def merge():
        say("%s: cameras, depth and the keyframes' colour into %s" % (lbl, input_json))
        kdoc = read_json(os.path.join(keys_dir, "transforms.json"))
        if len(kdoc["frames"]) != n:
            raise StepError(lbl, "the keyframe render lists %d frames, the depth pass %d" % (len(kdoc["frames"]), n))
        # The keyframe render's cameras: the frames' own intrinsics (the depth
        # pass may be smaller).
        doc = json.loads(json.dumps(kdoc))
        for meta in ("mm_scene", "blender"):
            if isinstance(doc.get(meta), dict):
                for k in ("depth_only", "frames_rendered", "rays", "pixels", "pass", "engine"):
                    doc[meta].pop(k, None)
        doc["mmsparse"] = {"keyframes": keys, "depth": "../depth", "keys": "../keys"}
        for i, e in enumerate(doc["frames"]):
            k = kdoc["frames"][i]
            if k.get("transform_matrix") != e.get("transform_matrix"):
                raise StepError(lbl, "frame %d: the keyframe render's camera differs from the depth pass's" % i)
            e.pop("file_path", None)
            e.pop("depth_file_path", None)
            if args.depth_scale == 1:  # the in-between's own depth: mmenc adds what no keyframe sees
                e["depth_file_path"] = os.path.join("..", "depth", ddoc["frames"][i]["depth_file_path"])
            if i in keys:
                if "file_path" not in k or "depth_file_path" not in k:
                    raise StepError(lbl, "keyframe %d was not rendered (%s/transforms.json)" % (i, keys_dir))
                e["file_path"] = os.path.join("..", "keys", k["file_path"])
                e["depth_file_path"] = os.path.join("..", "keys", k["depth_file_path"])
        tmp = input_dir + ".tmp"
        remove(tmp)
        os.makedirs(tmp)
        with open(os.path.join(tmp, "transforms.json"), "w") as f:
            json.dump(doc, f, indent=2)
            f.write("\n")
        remove(input_dir)
        os.replace(tmp, input_dir)

    t4 = p.step("step_4", lbl, {"merge": keys, "depth_scale": args.depth_scale}, [t1, t3], [input_dir], merge)

    # 5. The first encode: the masks.
    masks_dir = p.w("masks")
    first = p.w("first.mmv")
    lbl = label(5, "first encode")
    key_list = format_list(keys, ranges=False)
    mmenc = p.tool("mmenc")
    enc_base = [mmenc, input_json, "--keyframes", key_list] + mmenc_extra
    first_cmd = enc_base + ["-o", first + ".partial", "--write-masks", masks_dir + ".tmp", "-q"]
    user = None
    if args.user_masks:
        user = os.path.abspath(args.user_masks)

    def first_encode():
        say("%s: finding the pixels morphing cannot make (mmenc --write-masks) ..." % lbl)
        remove(masks_dir + ".tmp")
        remove(first + ".partial")
        p.run(first_cmd, "mmenc_first")
        summary_path = os.path.join(masks_dir + ".tmp", "masks.json")
        if not os.path.isfile(summary_path):
            raise StepError(lbl, "mmenc wrote no %s" % summary_path, first_cmd)
        if user:
            or_user_masks(lbl, masks_dir + ".tmp", user, width, height)
        os.replace(first + ".partial", first)
        remove(masks_dir)
        os.replace(masks_dir + ".tmp", masks_dir)

    t5 = p.step("step_5", lbl, {"cmd": first_cmd, "user_masks": user, "user_sig": signature(user) if user else None},
                [t4], [masks_dir, first], first_encode)
    mdoc = read_json(os.path.join(masks_dir, "masks.json"))
    mask_frames = sorted(int(e["frame"]) for e in mdoc["frames"]
                         if os.path.isfile(os.path.join(masks_dir, frame_file(int(e["frame"])))))
    inbetween_pixels = max(1, (n - len(keys)) * width * height)
    say("%s: %d pixels to render in %d in-betweens (%.2f %% of them)" % (
        lbl, mdoc["missing_pixels"], len(mask_frames), 100.0 * mdoc["missing_pixels"] / inbetween_pixels))

    # 6. The missing pixels.
    pixels_dir = p.w("pixels")
    lbl = label(6, "pixels")

    def render_pixels():
        say("%s: rendering the missing pixels of %d frames ..." % (lbl, len(mask_frames)))
        p.render(pixels_dir, "pixels", mask_frames, t6_key, args.chunk, mask_dir=masks_dir)
        os.makedirs(os.path.join(pixels_dir, "images"), exist_ok=True)

    t6_key = {"renderer": renderer.pixels("DIR", "MASKS"), "frames": mask_frames}
    t6 = p.step("step_6", lbl, t6_key, [t5], [pixels_dir], render_pixels)

    # 7. The final encode.
    stats = p.w("stats.json")
    final_masks = p.w("final_masks")
    lbl = label(7, "final encode")
    final_cmd = enc_base + ["-o", output + ".partial", "--sent-pixels", os.path.join(pixels_dir, "images"),
                            "--stats", stats + ".partial", "--write-masks", final_masks + ".tmp", "-q"]
    if args.exact:
        final_cmd.append("--exact-sent-pixels")

    def final_encode():
        say("%s: encoding with the rendered pixels sent (mmenc --sent-pixels%s) -> %s ..." % (
            lbl, " --exact-sent-pixels" if args.exact else "", output))
        for f in (output + ".partial", stats + ".partial", final_masks + ".tmp"):
            remove(f)
        p.run(final_cmd, "mmenc_final")
        # The encode is deterministic: its masks are step 5's (without the user's).
        a = read_json(os.path.join(final_masks + ".tmp", "masks.json"))
        b = {e["frame"]: e.get("encoder_total", e["total"]) for e in mdoc["frames"]}
        differ = [e["frame"] for e in a["frames"] if b.get(e["frame"]) != e["total"]]
        if differ:
            say("%s: warning: the final encode's masks differ from the first's in frames %s: those frames' "
                "sent pixels may not cover what is missing" % (lbl, format_list(differ)))
        os.replace(stats + ".partial", stats)
        remove(final_masks)
        os.replace(final_masks + ".tmp", final_masks)
        os.replace(output + ".partial", output)
        return {"masks_differ": differ}

    t7 = p.step("step_7", lbl, {"cmd": final_cmd, "output": output}, [t4, t5, t6], [output, stats], final_encode)

    # 8. The report, with the full render for comparison.
    lbl = label(8, "report")
    ref_dir, full_token = None, None
    if args.compare:
        ref_dir = p.w("full")

        def render_full():
            say("%s: rendering all %d frames in full for comparison ..." % (lbl, n))
            p.render(ref_dir, "full", list(range(n)), t8_key, args.chunk)

        t8_key = {"renderer": renderer.full("DIR", []), "frames": n}
        full_token = p.step("step_8_full", lbl + " (full render)", t8_key, [], [ref_dir], render_full)
    elif args.reference:
        ref_dir = os.path.abspath(args.reference)
        full_token = key_of([signature(os.path.join(ref_dir, "transforms.json")),
                             signature(os.path.join(ref_dir, "render_log.json"))])
    mmdec = p.tool("mmdec") if ref_dir else None
    psnr_json, full_psnr_json = p.w("psnr.json"), p.w("full_psnr.json")
    full_mmv, full_stats = p.w("full.mmv"), p.w("full_stats.json")
    tokens = [t7]
    if ref_dir:
        ref_json = os.path.join(ref_dir, "transforms.json")
        psnr_cmd = [mmdec, output, "--psnr", ref_json, "--json", psnr_json + ".partial", "-q"]

        def psnr():
            say("%s: PSNR against the full render (mmdec --psnr) ..." % lbl)
            remove(psnr_json + ".partial")
            p.run(psnr_cmd, "mmdec_psnr")
            os.replace(psnr_json + ".partial", psnr_json)

        tokens.append(p.step("step_8_psnr", lbl + " (PSNR)", psnr_cmd, [t7, full_token], [psnr_json], psnr))
        if not args.no_full_encode:
            fenc_cmd = [mmenc, ref_json, "-o", full_mmv + ".partial", "--stats", full_stats + ".partial",
                        "-q"] + mmenc_extra
            fpsnr_cmd = [mmdec, full_mmv, "--psnr", ref_json, "--json", full_psnr_json + ".partial", "-q"]

            def full_encode():
                say("%s: plain mmenc on the full render, for comparison ..." % lbl)
                for f in (full_mmv + ".partial", full_stats + ".partial", full_psnr_json + ".partial"):
                    remove(f)
                p.run(fenc_cmd, "mmenc_full")
                os.replace(full_mmv + ".partial", full_mmv)
                os.replace(full_stats + ".partial", full_stats)
                p.run(fpsnr_cmd, "mmdec_full_psnr")
                os.replace(full_psnr_json + ".partial", full_psnr_json)

            tokens.append(p.step("step_8_full_encode", lbl + " (mmenc on the full render)",
                                 {"enc": fenc_cmd, "psnr": fpsnr_cmd}, [full_token],
                                 [full_mmv, full_stats, full_psnr_json], full_encode))
    report_path = p.w("report.json")

    def report():
        doc = build_report(p, output, n, width, height, keys, plan_doc, mdoc, ref_dir,
                           psnr_json if ref_dir else None,
                           (full_stats, full_psnr_json) if ref_dir and not args.no_full_encode else None)
        write_json_atomic(report_path, doc)

    material = {"compare": bool(args.compare), "reference": ref_dir, "full_encode": not args.no_full_encode,
                "format": 1}
    p.step("step_8", lbl, material, tokens + [full_token], [report_path], report)
    doc = read_json(report_path)
    print(format_report(doc))
    return p


def or_user_masks(lbl, masks, user, width, height):
    """OR the user's masks (view-dependent materials) into mmenc's."""
    summary_path = os.path.join(masks, "masks.json")
    summary = read_json(summary_path)
    by_frame = {int(e["frame"]): e for e in summary["frames"]}
    used, ignored = 0, []
    for name in sorted(os.listdir(user)):
        m = re.fullmatch(r"frame_(\d{5})\.png", name)
        if not m:
            continue
        f = int(m.group(1))
        enc_mask = os.path.join(masks, name)
        if f not in by_frame or not os.path.isfile(enc_mask):
            ignored.append(f)
            continue
        try:
            uw, uh, u = read_png_channel0(os.path.join(user, name))
            ew, eh, e = read_png_channel0(enc_mask)
        except (OSError, ValueError, zlib.error) as err:
            raise StepError(lbl, "--user-masks: %s" % err)
        if (uw, uh) != (width, height):
            raise StepError(lbl, "--user-masks: %s is %dx%d, the frames are %dx%d" % (
                os.path.join(user, name), uw, uh, width, height))
        on = [a != 0 or b != 0 for a, b in zip(e, u)]
        entry = by_frame[f]
        entry.setdefault("encoder_total", entry["total"])
        entry["user"] = sum(1 for b in u if b)
        entry["total"] = sum(on)
        write_png_rgb_mask(enc_mask, width, height, on)
        used += 1
    summary.setdefault("encoder_missing_pixels", summary["missing_pixels"])
    summary["missing_pixels"] = sum(int(e["total"]) for e in summary["frames"])
    summary["user_masks"] = user
    write_json_atomic(summary_path, summary)
    say("%s: --user-masks: %d masks OR'ed in%s" % (
        lbl, used, "; ignored (keyframes or not in-betweens): %s" % format_list(ignored) if ignored else ""))


def pass_totals(log_path, pass_name=None):
    if not os.path.isfile(log_path):
        return None
    doc = read_json(log_path)
    if pass_name:
        doc = {"frames": [e for e in doc.get("frames", []) if e.get("pass") == pass_name]}
    t = log_totals(doc)
    t["seconds"] = round(t["seconds"], 3)
    return t


def predicted_missing(plan_doc, frame_pixels):
    """mmplan's unseen pixels of the in-betweens, in frame pixels (the plan
    may come from a smaller depth pass); None without a plan (--keyframes)."""
    unseen, w, h = plan_doc.get("unseen_pixels"), plan_doc.get("width"), plan_doc.get("height")
    if not isinstance(unseen, list) or not w or not h:
        return None
    return round(sum(unseen) * frame_pixels / (w * h))


def build_report(p, output, n, width, height, keys, plan_doc, mdoc, ref_dir, psnr_json, full_files):
    frame_pixels = width * height
    passes = {"depth": pass_totals(p.w("depth", "render_log.json")),
              "keyframes": pass_totals(p.w("keys", "render_log.json")),
              "pixels": pass_totals(p.w("pixels", "render_log.json"))}
    total = {k: sum((v or {}).get(k, 0) for v in passes.values()) for k in ("rays", "seconds")}
    total["seconds"] = round(total["seconds"], 3)
    colour_pixels = len(keys) * frame_pixels + ((passes["pixels"] or {}).get("pixels", mdoc["missing_pixels"]))
    stats = read_json(p.w("stats.json"))
    doc = {
        "output": os.path.abspath(output),
        "renderer": p.renderer.name,
        "frames": n, "width": width, "height": height,
        "keyframes": keys,
        "frames_rendered_in_full": len(keys),
        "pixels_rendered": colour_pixels,
        "pixels_full_render": n * frame_pixels,
        "pixels_share": colour_pixels / (n * frame_pixels),
        "missing_pixels": mdoc["missing_pixels"],
        "missing_pixels_predicted": predicted_missing(plan_doc, frame_pixels),
        "render": {"by_pass": passes, "total": total},
        "steps_seconds": p.step_seconds,
        "bytes": {"stream": os.path.getsize(output), "parts": stats.get("bytes"),
                  "sent_pixels": stats.get("sent_pixels")},
    }
    if ref_dir:
        full = pass_totals(os.path.join(ref_dir, "render_log.json"))
        doc["full_render"] = {"dir": ref_dir, "render": full}
        if full and full["seconds"] > 0:
            doc["render_seconds_share"] = total["seconds"] / full["seconds"]
        if full and full["rays"] > 0:
            doc["rays_share"] = total["rays"] / full["rays"]
        ps = read_json(psnr_json)
        doc["psnr"] = {k: ps.get(k) for k in ("psnr", "psnr_keyframes", "psnr_inbetweens")}
        if full_files:
            fs, fp = read_json(full_files[0]), read_json(full_files[1])
            doc["full_render_mmenc"] = {
                "bytes": fs.get("bytes", {}).get("total"), "keyframes": fs.get("keyframes"),
                "psnr": {k: fp.get(k) for k in ("psnr", "psnr_keyframes", "psnr_inbetweens")}}
    return doc


def format_report(d):
    def db(v):
        return "inf" if v is None else "%.2f" % v

    n, lines = d["frames"], []
    lines.append("mmsparse: %s: %d frames at %dx%d (%s)" % (d["output"], n, d["width"], d["height"], d["renderer"]))
    lines.append("  keyframes rendered in full: %d of %d (%s)" % (
        d["frames_rendered_in_full"], n, format_list(d["keyframes"], ranges=False)))
    predicted = d.get("missing_pixels_predicted")
    lines.append("  pixels rendered: %d of %d (%.2f %%): keyframes %d x %d, missing pixels %d%s" % (
        d["pixels_rendered"], d["pixels_full_render"], 100 * d["pixels_share"], d["frames_rendered_in_full"],
        d["width"] * d["height"], d["missing_pixels"],
        " (mmplan predicted %d unseen)" % predicted if isinstance(predicted, int) else ""))
    for name, t in d["render"]["by_pass"].items():
        if t:
            lines.append("  render %-9s %4d frames, %12d rays, %9.2f s" % (name + ":", t["frames"], t["rays"],
                                                                         t["seconds"]))
    tot = d["render"]["total"]
    line = "  render total:     %12d rays, %9.2f s" % (tot["rays"], tot["seconds"])
    lines.append(line)
    full = (d.get("full_render") or {}).get("render")
    if full:
        lines.append("  full render:      %12d rays, %9.2f s (%d frames): this run %.1f %% of the rays, %.1f %% "
                     "of the render seconds" % (full["rays"], full["seconds"], full["frames"],
                                                100 * d.get("rays_share", float("nan")),
                                                100 * d.get("render_seconds_share", float("nan"))))
    b = d["bytes"]
    sp = b.get("sent_pixels") or {}
    parts = b.get("parts") or {}
    lines.append("  bytes: %d (keyframes %s, maps %s, residuals %s, sent pixels %s in %s frames)" % (
        b["stream"], parts.get("keyframes"), parts.get("maps"), parts.get("residuals"), sp.get("bytes"),
        sp.get("frames")))
    if "psnr" in d:
        ps = d["psnr"]
        lines.append("  PSNR against the full render: %s dB (keyframes %s dB, in-betweens %s dB)" % (
            db(ps["psnr"]), db(ps["psnr_keyframes"]), db(ps["psnr_inbetweens"])))
    if "full_render_mmenc" in d:
        f = d["full_render_mmenc"]
        lines.append("  mmenc on the full render: %s bytes, %s keyframes, PSNR %s dB (in-betweens %s dB)" % (
            f["bytes"], f["keyframes"], db(f["psnr"]["psnr"]), db(f["psnr"]["psnr_inbetweens"])))
    return "\n".join(lines)


# ---------------------------------------------------------------------------


def parse_args(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=HELP, epilog=EPILOG,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("-o", "--output", required=True, help="the final stream (.mmv)")
    ap.add_argument("--work", help="work directory (default: OUTPUT.work); re-run with it to resume")
    ap.add_argument("--renderer", nargs="+", default=["mmscene"], metavar="NAME",
                    help="the renderer: mmscene (default) or blender (see below; not blender FILE.blend)")
    g = ap.add_argument_group("the scene (passed to the renderer)")
    g.add_argument("--path", help="camera path (mmscene: slide, orbit, dolly, pan, walk, static; default orbit; "
                   "blender: arc, crane, still)")
    g.add_argument("--frames", type=int, help="number of frames (the renderer's default if not given)")
    g.add_argument("--size", help="WxH (the renderer's default if not given)")
    g.add_argument("--supersample", type=int, help="mmscene: K x K colour samples per pixel")
    g.add_argument("--glossy", action="store_true", help="mmscene: glossy (view-dependent) highlights on the spheres")
    g.add_argument("--sky", action="store_true", help="mmscene: an open ceiling")
    g.add_argument("--mmscene-args", help="more mmscene options for every render, e.g. \"--threads 2\"")
    g.add_argument("--blender-args", help="more render_scene.py options, e.g. \"--samples 32\"")
    g.add_argument("--blender", default="blender", help="the blender executable (default: blender)")
    g.add_argument("--blender-script", help="render_scene.py (default: the repository's "
                   "scripts/blender/render_scene.py)")
    g.add_argument("--chunk", type=int, default=8, help="frames per render job, the unit of resuming (default 8)")
    g = ap.add_argument_group("planning and encoding")
    g.add_argument("--max-keyint", type=int, help="mmplan: the longest arc, frames")
    g.add_argument("--depth-scale", type=int, default=2,
                   help="render the depth pass at 1/S of the frame size in each direction (default 2: a "
                   "quarter of its rays; the plan needs no more). 1: full size, and mmenc then also adds "
                   "the surfaces no keyframe sees to the masks (measured: little beyond its holes)")
    g.add_argument("--mmplan-args", help="more mmplan options")
    g.add_argument("--keyframes", help="these keyframes (e.g. 0,9,17 or 0-3,8) instead of mmplan's")
    g.add_argument("--user-masks", metavar="DIR",
                   help="DIR/frame_NNNNN.png (255 = render this pixel, e.g. view-dependent materials), OR'ed "
                   "into the encoder's masks")
    g.add_argument("--exact", action="store_true", help="send the rendered pixels losslessly "
                   "(mmenc --exact-sent-pixels); by default lossless or coded, whichever costs less")
    g.add_argument("--mmenc-args", help="more mmenc options for every encode, e.g. \"--quality 80\"")
    g = ap.add_argument_group("comparison")
    g.add_argument("--compare", action="store_true",
                   help="also render every frame in full (WORK/full, timed) and compare")
    g.add_argument("--reference", metavar="DIR", help="compare against DIR/transforms.json, a full render "
                   "(its DIR/render_log.json, if any, gives its render time)")
    g.add_argument("--no-full-encode", action="store_true",
                   help="with --compare or --reference: do not also encode the full render with plain mmenc")
    ap.add_argument("--bin", help="where mmscene, mmplan, mmenc and mmdec are (default: this script's directory)")
    ap.add_argument("-v", "--verbose", action="store_true", help="show the tools' own output")
    args = ap.parse_args(argv)
    args.blend = None
    if args.renderer[0] not in ("mmscene", "blender") or len(args.renderer) > 2 or (
            args.renderer[0] == "mmscene" and len(args.renderer) > 1):
        ap.error("--renderer: mmscene or blender [FILE.blend], not '%s'" % " ".join(args.renderer))
    if len(args.renderer) == 2:
        args.blend = args.renderer[1]
    args.renderer = args.renderer[0]
    if args.compare and args.reference:
        ap.error("--compare and --reference do not combine")
    if args.frames is not None and args.frames < 2:
        ap.error("--frames: at least 2")
    if args.size and not re.fullmatch(r"[1-9]\d*x[1-9]\d*", args.size):
        ap.error("--size '%s' is not WxH" % args.size)
    if args.depth_scale < 1:
        ap.error("--depth-scale: at least 1")
    if args.chunk < 1:
        ap.error("--chunk: at least 1")
    if args.user_masks and not os.path.isdir(args.user_masks):
        ap.error("--user-masks '%s' is not a directory" % args.user_masks)
    if args.reference and not os.path.isfile(os.path.join(args.reference, "transforms.json")):
        ap.error("--reference '%s' has no transforms.json" % args.reference)
    return args


def default_bin():
    here = os.path.dirname(os.path.realpath(__file__))
    if os.access(os.path.join(here, "mmenc"), os.X_OK):
        return here
    # Run from the source tree (tools/mmsparse.py): the default build.
    build = os.path.normpath(os.path.join(here, "..", "build", "bin"))
    return build if os.path.isdir(build) else here


def main(argv):
    args = parse_args(argv)
    bin_dir = os.path.abspath(args.bin) if args.bin else default_bin()
    output = os.path.abspath(args.output)
    work = os.path.abspath(args.work or args.output + ".work")
    renderer = Mmscene(args, bin_dir) if args.renderer == "mmscene" else Blender(args, bin_dir)
    needed = ["mmenc"] + ([] if args.keyframes else ["mmplan"]) + (["mmdec"] if args.compare or args.reference else [])
    absent = [t for t in needed if not os.access(os.path.join(bin_dir, t), os.X_OK)]
    if absent:
        say("%s: %s not in %s (build them, or give --bin DIR)" % (PROG, " and ".join(absent), bin_dir))
        return 1
    os.makedirs(work, exist_ok=True)
    lock = os.open(work, os.O_RDONLY)  # the work directory itself: nothing written to lock it
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as e:
        if e.errno in (errno.EAGAIN, errno.EACCES):
            say("%s: another mmsparse is working in %s" % (PROG, work))
            return 1
        raise

    def on_signal(signum, frame):
        raise Interrupted(signal.Signals(signum).name)

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGHUP, on_signal)
    say("%s: work directory %s" % (PROG, work))
    t0 = time.monotonic()
    try:
        p = run_pipeline(args, work, output, renderer, bin_dir)
    except StepError as e:
        say(e.describe())
        remove(output + ".partial")
        return 1
    except (KeyboardInterrupt, Interrupted):
        say("%s: interrupted; run the same command again to resume from %s" % (PROG, work))
        remove(output + ".partial")
        return 130
    if p.ran:
        say("%s: done in %.1f s (%d steps run, %d skipped); report: %s" % (
            PROG, time.monotonic() - t0, len(p.ran), len(p.skipped), os.path.join(work, "report.json")))
    else:
        say("%s: nothing to do: every step was done before (report: %s)" % (PROG, os.path.join(work, "report.json")))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

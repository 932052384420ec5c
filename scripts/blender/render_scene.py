# Renders a test scene with Blender's Cycles on the CPU into the layout mmenc
# reads: DIR/images/frame_NNNNN.png (8-bit sRGB), DIR/depth/frame_NNNNN.exr
# (multilayer EXR holding ViewLayer.Depth.Z: in Blender 3.x Cycles writes the
# planar depth, distance along the view axis, measured against the ground)
# and DIR/transforms.json (nerfstudio style, camera-to-world, depth_kind
# "planar"). The scene is built here, so no asset is needed: a textured ground,
# boxes, spheres, a torus, thin poles and a wire, under an open sky (depth
# 1e10), with a curved camera path (an arc whose radius and height change).
#   blender -b -P render_scene.py -- --out DIR [--frames 24] [--size 320x240] [--seed 0]
#           [--samples 16] [--point-sampled] [--path arc|crane|still]
#           [--only-frames LIST] [--depth-only | --pixels MASKDIR]
#
# Rendering less (issue 18), as mmscene does it:
#   --only-frames 0,8,16 (or 0-4,9): render only those frames; transforms.json
#     still lists every frame's camera, the others without file_path or
#     depth_file_path.
#   --depth-only: a cheap depth pass (Workbench, no anti-aliasing: one
#     rasterised sample at each pixel centre) writing only DIR/depth/*.exr, the
#     same multilayer EXR layout (ViewLayer.Depth.Z, planar, sky 1e10; its
#     Combined layer is Workbench's flat shading) as the Cycles path; frames
#     get depth_file_path only. Cycles' depth is that of the pixel centre too
#     (the same with and without --point-sampled): the two agree to the depth
#     buffer's precision (median 2e-5 m, 99th percentile < 1 mm at 320x240)
#     except on a pixel or two per frame at the silhouettes of the thin poles
#     and the wire, where rasterising and ray tracing pick different sides.
#   --pixels MASKDIR: for each frame with MASKDIR/frame_NNNNN.png (grey, the
#     frame size, nonzero = render), Cycles renders only the bounding box of
#     the mask's nonzero pixels (one border render per frame: Blender syncs the
#     whole scene for every render, so several small borders would each pay
#     that) and writes DIR/images/frame_NNNNN.png as RGBA of the full frame
#     size: alpha 255 and the Cycles colour on masked pixels, 0 elsewhere.
#     No depth is written (the depth pass has it); frames get file_path only.
# Every run writes DIR/render_log.json, in mmscene's format: per rendered frame
# {frame, pass: full|depth|pixels, pixels (actually rendered: the border's area
# for --pixels), rays (camera samples: pixels x samples for Cycles, one per
# pixel for the depth pass), seconds (render and write, Cycles' scene sync
# included)} and totals; entries of an earlier log in DIR for other (frame,
# pass) pairs are kept. Nothing is deleted: files of frames not rendered stay
# (transforms.json, replaced by each run, lists only this run's), so give each
# pass its own DIR if each pass's transforms.json is wanted.
import argparse
import json
import math
import os
import shutil
import struct
import sys
import tempfile
import time
import traceback
import zlib

import bpy
import numpy as np
from mathutils import Vector

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
ap = argparse.ArgumentParser(prog="render_scene.py")
ap.add_argument("--out", required=True)
ap.add_argument("--frames", type=int, default=24)
ap.add_argument("--size", default="320x240")
ap.add_argument("--samples", type=int, default=16)
ap.add_argument("--point-sampled", action="store_true",
                help="every sample at the pixel centre (no pixel filter): aliased, like a point-sampling renderer")
ap.add_argument("--path", default="arc", choices=["arc", "crane", "still"])
ap.add_argument("--seed", type=int, default=0,
                help="Cycles' sampling seed: two renders with different seeds differ only by noise, "
                     "whose PSNR is the render's noise floor")
ap.add_argument("--only-frames", metavar="LIST",
                help="render only these frames, e.g. 0,8,16 or 0-4,9; the others are cameras only")
ap.add_argument("--depth-only", action="store_true",
                help="a cheap depth pass (Workbench): depth EXRs only, no colour")
ap.add_argument("--pixels", metavar="MASKDIR",
                help="render (Cycles) only the bounding box of MASKDIR/frame_NNNNN.png's nonzero pixels, "
                     "frames without a mask not at all; RGBA PNGs, alpha = the mask")
args = ap.parse_args(argv)
try:
    width, height = (int(v) for v in args.size.split("x"))
    assert width >= 1 and height >= 1
except (ValueError, AssertionError):
    ap.error("--size '%s' is not WxH" % args.size)
if args.frames < 1:
    ap.error("--frames must be at least 1")
if args.depth_only and args.pixels:
    ap.error("--depth-only and --pixels do not combine (the depth pass renders whole frames without colour; "
             "--pixels renders colour for masked pixels)")
if args.pixels and not os.path.isdir(args.pixels):
    ap.error("--pixels '%s' is not a directory" % args.pixels)


def parse_frame_list(text, count):
    """'0,8,16' or '0-4,9' (ranges inclusive) as a sorted set in [0, count)."""
    out = set()
    for item in text.split(","):
        a, dash, b = item.partition("-")
        if not a.isdigit() or (dash and not b.isdigit()):
            raise ValueError("'%s' is not a frame index or range" % item)
        a, b = int(a), int(b) if dash else int(a)
        if b < a:
            raise ValueError("range '%s' runs backwards" % item)
        if b >= count:
            raise ValueError("frame %d is not in [0, %d]" % (b, count - 1))
        out.update(range(a, b + 1))
    return out


only = None
if args.only_frames is not None:
    try:
        only = parse_frame_list(args.only_frames, args.frames)
    except ValueError as e:
        ap.error("--only-frames '%s': %s (%d frames: 0-%d)" % (args.only_frames, e, args.frames, args.frames - 1))
pass_name = "depth" if args.depth_only else "pixels" if args.pixels else "full"

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene


def material(name, build):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nodes, links = m.node_tree.nodes, m.node_tree.links
    bsdf = nodes["Principled BSDF"]
    bsdf.inputs["Roughness"].default_value = 0.6
    build(nodes, links, bsdf)
    return m


def checker(scale, a, b):
    def build(nodes, links, bsdf):
        t = nodes.new("ShaderNodeTexChecker")
        t.inputs["Scale"].default_value = scale
        t.inputs["Color1"].default_value = (*a, 1)
        t.inputs["Color2"].default_value = (*b, 1)
        links.new(t.outputs["Color"], bsdf.inputs["Base Color"])
    return build


def brick(nodes, links, bsdf):
    t = nodes.new("ShaderNodeTexBrick")
    t.inputs["Scale"].default_value = 6
    links.new(t.outputs["Color"], bsdf.inputs["Base Color"])


def noise(colour):
    def build(nodes, links, bsdf):
        t = nodes.new("ShaderNodeTexNoise")
        t.inputs["Scale"].default_value = 12
        ramp = nodes.new("ShaderNodeValToRGB")
        ramp.color_ramp.elements[0].color = (*[c * 0.3 for c in colour], 1)
        ramp.color_ramp.elements[1].color = (*colour, 1)
        links.new(t.outputs["Fac"], ramp.inputs["Fac"])
        links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    return build


def solid(colour, metallic=0.0):
    def build(nodes, links, bsdf):
        bsdf.inputs["Base Color"].default_value = (*colour, 1)
        bsdf.inputs["Metallic"].default_value = metallic
    return build


def add(obj_op, mat, **kw):
    obj_op(**kw)
    o = bpy.context.active_object
    o.data.materials.append(mat)
    return o


add(bpy.ops.mesh.primitive_plane_add, material("ground", checker(40, (0.8, 0.8, 0.75), (0.15, 0.2, 0.25))),
    size=30, location=(0, 0, 0))
add(bpy.ops.mesh.primitive_cube_add, material("bricks", brick), size=1.6, location=(-1.5, 1.0, 0.8))
add(bpy.ops.mesh.primitive_cube_add, material("crate", noise((0.7, 0.45, 0.2))), size=1.0,
    location=(1.8, -0.8, 0.5), rotation=(0, 0, 0.6))
add(bpy.ops.mesh.primitive_uv_sphere_add, material("ball", checker(8, (0.9, 0.2, 0.1), (0.95, 0.9, 0.2))),
    radius=0.7, location=(0.4, 2.2, 0.7), segments=48, ring_count=24)
add(bpy.ops.mesh.primitive_uv_sphere_add, material("chrome", solid((0.8, 0.8, 0.85), 1.0)), radius=0.45,
    location=(-0.3, -1.6, 0.45), segments=48, ring_count=24)
add(bpy.ops.mesh.primitive_torus_add, material("ring", noise((0.2, 0.6, 0.3))), location=(2.6, 1.8, 0.4),
    major_radius=0.6, minor_radius=0.2)
pole = material("pole", solid((0.1, 0.1, 0.1)))
for i, (x, y) in enumerate([(-3.0, -1.0), (-3.0, 2.5), (3.5, -2.5)]):
    add(bpy.ops.mesh.primitive_cylinder_add, pole, radius=0.02, depth=3.0, location=(x, y, 1.5))
# A wire between two poles: thinner than a pixel at this distance.
wire = add(bpy.ops.mesh.primitive_cylinder_add, pole, radius=0.006, depth=3.5, location=(-3.0, 0.75, 2.9))
wire.rotation_euler = (math.pi / 2, 0, 0)

world = bpy.data.worlds.new("sky")
scene.world = world
world.use_nodes = True
sky = world.node_tree.nodes.new("ShaderNodeTexSky")
sky.sky_type = "HOSEK_WILKIE"
world.node_tree.links.new(sky.outputs["Color"], world.node_tree.nodes["Background"].inputs["Color"])
bpy.ops.object.light_add(type="SUN", location=(0, 0, 10), rotation=(0.6, 0.2, 0.8))
bpy.context.active_object.data.energy = 3.0

bpy.ops.object.camera_add()
cam = bpy.context.active_object
scene.camera = cam
cam.data.lens_unit = "FOV"
cam.data.angle = math.radians(60)
cam.data.clip_start = 0.05
cam.data.clip_end = 1000


def pose(u):
    target = Vector((0.2, 0.5, 0.6))
    if args.path == "still":
        u = 0
    if args.path == "crane":
        eye = Vector((-4.5 + 5.0 * u, -6.0 + 1.5 * u, 1.0 + 2.5 * u * u))
    else:
        a = math.radians(-110 + 70 * u)
        r = 6.5 - 1.5 * u
        eye = Vector((r * math.cos(a), r * math.sin(a), 1.4 + 0.8 * math.sin(math.pi * u)))
    return eye, (target - eye).to_track_quat("-Z", "Y")


scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = args.samples
# Debian's Blender has no denoiser: the remaining path-tracing noise differs
# from frame to frame, which no interpolation can predict (more samples
# lower it).
scene.cycles.use_denoising = False
scene.cycles.seed = args.seed
scene.cycles.use_animated_seed = False
scene.render.filter_size = 0.01 if args.point_sampled else 1.5
scene.cycles.max_bounces = 4
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.resolution_percentage = 100
scene.view_layers[0].use_pass_z = True
scene.view_settings.view_transform = "Standard"
# No dither: Blender's dither noise follows the coordinates in the image it
# writes, so a border render (--pixels) would get a pattern other than the full
# frame's (1-2 levels); without it the border's pixels are the full render's
# exactly (same seed). Dither is also noise no interpolation can predict.
scene.render.dither_intensity = 0.0
if args.depth_only:
    # The cheap pass: Workbench rasterises with OpenGL (headless through
    # surfaceless EGL); no anti-aliasing, so depth is sampled at pixel centres.
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.display.render_aa = "OFF"
    scene.display.shading.light = "FLAT"
    scene.display.shading.color_type = "SINGLE"


def write_png_rgba(path, rgba):
    """An 8-bit RGBA PNG from an (h, w, 4) uint8 array, rows top to bottom."""
    h, w, _ = rgba.shape
    raw = b"".join(b"\x00" + rgba[y].tobytes() for y in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    tmp = path + ".tmp"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def read_png(path):
    """An image file as an (h, w, 4) float array of its stored values in [0, 1], rows top to bottom."""
    img = bpy.data.images.load(path, check_existing=False)
    try:
        w, h = img.size
        px = np.empty(w * h * 4, dtype=np.float32)
        img.pixels.foreach_get(px)
    finally:
        bpy.data.images.remove(img)
    return px.reshape(h, w, 4)[::-1]


def save_render(path, file_format, color_mode, color_depth):
    scene.render.image_settings.file_format = file_format
    scene.render.image_settings.color_mode = color_mode
    scene.render.image_settings.color_depth = color_depth
    bpy.data.images["Render Result"].save_render(path, scene=scene)


def render_pixels(name, mask_path, tmp_dir):
    """--pixels: Cycles renders the mask's bounding box; the full-size RGBA PNG. Returns the pixels rendered."""
    mask = read_png(mask_path)
    if mask.shape[:2] != (height, width):
        print("render_scene.py: --pixels: %s is %dx%d, the frames are %dx%d" %
              (mask_path, mask.shape[1], mask.shape[0], width, height), file=sys.stderr)
        sys.exit(1)
    on = mask[:, :, 0] > 0
    rgba = np.zeros((height, width, 4), dtype=np.uint8)
    ys, xs = np.nonzero(on)
    if len(ys) == 0:
        write_png_rgba(os.path.join(args.out, "images", name + ".png"), rgba)
        return 0
    x0, x1, y0, y1 = int(xs.min()), int(xs.max()), int(ys.min()), int(ys.max())
    # Blender and Cycles take the border's pixels as int(border * size), y up:
    # a quarter pixel inside each edge makes that exactly [x0, x1] x [y0, y1].
    r = scene.render
    r.use_border = True
    r.use_crop_to_border = True
    r.border_min_x = (x0 + 0.25) / width
    r.border_max_x = min(1.0, (x1 + 1.25) / width)
    r.border_min_y = (height - 1 - y1 + 0.25) / height
    r.border_max_y = min(1.0, (height - y0 + 0.25) / height)
    bpy.ops.render.render()
    crop_path = os.path.join(tmp_dir, name + ".png")
    save_render(crop_path, "PNG", "RGB", "8")
    crop = read_png(crop_path)
    if crop.shape[:2] != (y1 - y0 + 1, x1 - x0 + 1):
        raise RuntimeError("the border render of %s is %dx%d, not the %dx%d asked for" %
                           (name, crop.shape[1], crop.shape[0], x1 - x0 + 1, y1 - y0 + 1))
    box = np.rint(crop[:, :, :3] * 255).astype(np.uint8)
    sub = on[y0:y1 + 1, x0:x1 + 1]
    rgba[y0:y1 + 1, x0:x1 + 1, :3] = np.where(sub[:, :, None], box, 0)
    rgba[y0:y1 + 1, x0:x1 + 1, 3] = np.where(sub, 255, 0)
    write_png_rgba(os.path.join(args.out, "images", name + ".png"), rgba)
    return (x1 - x0 + 1) * (y1 - y0 + 1)


def write_render_log(entries_now):
    """DIR/render_log.json as mmscene writes it, keeping an earlier log's other (frame, pass) entries."""
    path = os.path.join(args.out, "render_log.json")
    entries = {}
    if os.path.exists(path):
        try:
            with open(path) as f:
                for e in json.load(f)["frames"]:
                    entries[(int(e["frame"]), str(e["pass"]))] = e
        except (ValueError, KeyError, TypeError) as e:
            print("render_scene.py: %s is not a render log (%s): replacing it" % (path, e), file=sys.stderr)
            entries = {}
    for e in entries_now:
        entries[(e["frame"], e["pass"])] = e
    frames = [entries[k] for k in sorted(entries)]
    by_pass = {}
    for e in frames:
        b = by_pass.setdefault(e["pass"], {"frames": 0, "pixels": 0, "rays": 0, "seconds": 0.0})
        b["frames"] += 1
        b["pixels"] += e.get("pixels", 0)
        b["rays"] += e.get("rays", 0)
        b["seconds"] = round(b["seconds"] + e.get("seconds", 0.0), 6)
    doc = {"generator": "blender", "frames": frames,
           "totals": {"frames": len(frames), "pixels": sum(e.get("pixels", 0) for e in frames),
                      "rays": sum(e.get("rays", 0) for e in frames),
                      "seconds": round(sum(e.get("seconds", 0.0) for e in frames), 6), "by_pass": by_pass}}
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


def main():
    if not args.depth_only:
        os.makedirs(os.path.join(args.out, "images"), exist_ok=True)
    if not args.pixels:
        os.makedirs(os.path.join(args.out, "depth"), exist_ok=True)
    # A stale transforms.json would describe files this run replaces; the new one
    # is written last.
    if os.path.exists(os.path.join(args.out, "transforms.json")):
        os.remove(os.path.join(args.out, "transforms.json"))
    tmp_dir = tempfile.mkdtemp(prefix="render_scene-")
    frames, log = [], []
    start = time.perf_counter()
    try:
        for i in range(args.frames):
            u = i / max(args.frames - 1, 1)
            eye, rot = pose(u)
            cam.location = eye
            cam.rotation_mode = "QUATERNION"
            cam.rotation_quaternion = rot
            bpy.context.view_layer.update()
            name = "frame_%05d" % i
            m = cam.matrix_world
            entry = {"transform_matrix": [[m[r][c] for c in range(4)] for r in range(4)]}
            frames.append(entry)
            mask_path = os.path.join(args.pixels, name + ".png") if args.pixels else None
            if (only is not None and i not in only) or (mask_path and not os.path.exists(mask_path)):
                continue
            t0 = time.perf_counter()
            if args.pixels:
                pixels = render_pixels(name, mask_path, tmp_dir)
                entry["file_path"] = "images/%s.png" % name
            else:
                bpy.ops.render.render()
                pixels = width * height
                if not args.depth_only:
                    save_render(os.path.join(args.out, "images", name + ".png"), "PNG", "RGB", "8")
                    entry["file_path"] = "images/%s.png" % name
                save_render(os.path.join(args.out, "depth", name + ".exr"), "OPEN_EXR_MULTILAYER", "RGB", "32")
                entry["depth_file_path"] = "depth/%s.exr" % name
            seconds = time.perf_counter() - t0
            rays = pixels * (1 if args.depth_only else args.samples)
            log.append({"frame": i, "pass": pass_name, "pixels": pixels, "rays": rays, "seconds": round(seconds, 6)})
            print("rendered %s (%d of %d, %s pass: %d pixels, %.3f s)" % (name, i + 1, args.frames, pass_name, pixels,
                                                                         seconds), flush=True)
    finally:
        shutil.rmtree(tmp_dir, ignore_errors=True)

    fl = 0.5 * width / math.tan(0.5 * cam.data.angle)  # the angle spans the wider side
    doc = {"w": width, "h": height, "fl_x": fl, "fl_y": fl, "cx": width / 2, "cy": height / 2,
           "depth_kind": "planar", "frames": frames}
    if only is not None or pass_name != "full":
        doc["blender"] = {"pass": pass_name, "engine": scene.render.engine, "frames_rendered": len(log)}
    tmp = os.path.join(args.out, "transforms.json.tmp")
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
    os.replace(tmp, os.path.join(args.out, "transforms.json"))
    write_render_log(log)
    total = time.perf_counter() - start
    print("render_scene.py: %s pass, %d of %d frames rendered, %d pixels, %.2f s (%.3f s per rendered frame)" %
          (pass_name, len(log), args.frames, sum(e["pixels"] for e in log), total, total / max(len(log), 1)),
          flush=True)


# Blender catches what a -P script raises and exits 0 unless it was started
# with --python-exit-code: exit 1 here whoever started it.
try:
    main()
except Exception:
    traceback.print_exc()
    sys.exit(1)

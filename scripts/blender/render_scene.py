# Renders a test scene with Blender's Cycles on the CPU into the layout mmenc
# reads: DIR/images/frame_NNNNN.png (8-bit sRGB), DIR/depth/frame_NNNNN.exr
# (multilayer EXR holding ViewLayer.Depth.Z: in Blender 3.x Cycles writes the
# planar depth, distance along the view axis, measured against the ground)
# and DIR/transforms.json (nerfstudio style, camera-to-world, depth_kind
# "planar"). The scene is built here, so no asset is needed: a textured ground,
# boxes, spheres, a torus, thin poles and a wire, under an open sky (depth
# 1e10), with a curved camera path (an arc whose radius and height change).
#   blender -b -P render_scene.py -- --out DIR [--frames 24] [--size 320x240]
#           [--samples 16] [--point-sampled] [--path arc|crane|still]
import argparse
import json
import math
import os
import sys

import bpy
from mathutils import Vector

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
ap = argparse.ArgumentParser()
ap.add_argument("--out", required=True)
ap.add_argument("--frames", type=int, default=24)
ap.add_argument("--size", default="320x240")
ap.add_argument("--samples", type=int, default=16)
ap.add_argument("--point-sampled", action="store_true",
                help="every sample at the pixel centre (no pixel filter): aliased, like a point-sampling renderer")
ap.add_argument("--path", default="arc", choices=["arc", "crane", "still"])
args = ap.parse_args(argv)
width, height = (int(v) for v in args.size.split("x"))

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
scene.cycles.seed = 0
scene.cycles.use_animated_seed = False
scene.render.filter_size = 0.01 if args.point_sampled else 1.5
scene.cycles.max_bounces = 4
scene.render.resolution_x, scene.render.resolution_y = width, height
scene.render.resolution_percentage = 100
scene.view_layers[0].use_pass_z = True
scene.view_settings.view_transform = "Standard"

os.makedirs(os.path.join(args.out, "images"), exist_ok=True)
os.makedirs(os.path.join(args.out, "depth"), exist_ok=True)
frames = []
for i in range(args.frames):
    u = i / max(args.frames - 1, 1)
    eye, rot = pose(u)
    cam.location = eye
    cam.rotation_mode = "QUATERNION"
    cam.rotation_quaternion = rot
    bpy.context.view_layer.update()
    name = "frame_%05d" % i
    bpy.ops.render.render()
    result = bpy.data.images["Render Result"]
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    scene.render.image_settings.color_depth = "8"
    result.save_render(os.path.join(args.out, "images", name + ".png"), scene=scene)
    scene.render.image_settings.file_format = "OPEN_EXR_MULTILAYER"
    scene.render.image_settings.color_depth = "32"
    result.save_render(os.path.join(args.out, "depth", name + ".exr"), scene=scene)
    m = cam.matrix_world
    frames.append({"file_path": "images/%s.png" % name, "depth_file_path": "depth/%s.exr" % name,
                   "transform_matrix": [[m[r][c] for c in range(4)] for r in range(4)]})
    print("rendered %s (%d of %d)" % (name, i + 1, args.frames), flush=True)

fl = 0.5 * width / math.tan(0.5 * cam.data.angle)  # the angle spans the wider side
with open(os.path.join(args.out, "transforms.json"), "w") as f:
    json.dump({"w": width, "h": height, "fl_x": fl, "fl_y": fl, "cx": width / 2, "cy": height / 2,
               "depth_kind": "planar", "frames": frames}, f, indent=1)

"""Open Billow exports the way an artist would, in Blender 4.5 LTS, and print what Blender sees.

Runs with Blender's Python module (bpy 4.5 from PyPI, Python 3.11):

    python3.11 -m venv /tmp/bpyenv && /tmp/bpyenv/bin/pip install 'bpy==4.5.*'
    /tmp/bpyenv/bin/python scripts/blender-check.py --glb cape.glb --obj cape.obj --pc2 cape.pc2 \
        --frame 17 --vertex 1234 [--fps 30]
    /tmp/bpyenv/bin/python scripts/blender-check.py --usd cape.usda --frame 17 --vertex 1234 --fps 30

or inside Blender: blender -b -P scripts/blender-check.py -- <same arguments>.

For the glb: File > Import > glTF 2.0 (shape keys with an action). For the PC2: File > Import >
Wavefront OBJ, then a Mesh Cache modifier (format PC2) on the imported object. For the USD: File >
Import > Universal Scene Description, which gives the cape a Mesh Sequence Cache modifier reading
its time-sampled points; with --usd the report also holds every vertex's position at the frame.
Each step uses the settings docs/export.md tells artists to use. With --original (the user's cape file the export was
made from) it also imports that file and compares, vertex by vertex, its cape with the export's rest
mesh: the same count and order mean the export can replace the original. It prints vertex counts, the shape-key count, the
action's frame range and the position of one vertex at one frame, in Billow's coordinates (metres,
y up; Blender's importers turn y-up into z-up, which this script turns back), as JSON last so a
test or a person can compare it with the core's frame.
"""

import argparse
import json
import sys

import bpy


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--glb", help="a .glb from the exact or compact export")
    p.add_argument("--obj", help="the rest mesh of a PC2 export")
    p.add_argument("--pc2", help="the point cache (needs --obj)")
    p.add_argument("--usd", help="a .usda from the USD export")
    p.add_argument("--frame", type=float, default=10, help="Blender frame to sample (0 = first exported frame)")
    p.add_argument("--vertex", type=int, default=0, help="vertex index to sample (Billow's vertex order)")
    p.add_argument("--fps", type=int, default=30, help="scene frame rate to set before importing (the export's fps)")
    p.add_argument(
        "--original",
        help="the user's cape file the export was made from (.glb/.gltf/.obj): its vertex count and order are compared with the export's",
    )
    return p.parse_args(argv)


def fresh_scene(fps):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = fps
    scene.render.fps_base = 1
    return scene


def to_billow(world_co):
    # Blender is z up, glTF/Billow y up: Blender (x, y, z) = Billow (x, -z, y).
    return [round(world_co.x, 6), round(world_co.z, 6), round(-world_co.y, 6)]


def evaluated_positions(obj, scene, frame):
    """The object's vertices as Blender plays them at `frame` (shape keys, modifiers, caches), in Billow's axes."""
    scene.frame_set(int(frame), subframe=frame - int(frame))
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        return [to_billow(obj.matrix_world @ v.co) for v in mesh.vertices]
    finally:
        evaluated.to_mesh_clear()


def sample(obj, scene, frame, vertex):
    return evaluated_positions(obj, scene, frame)[vertex]


def check_glb(path, args):
    scene = fresh_scene(args.fps)
    bpy.ops.import_scene.gltf(filepath=path, merge_vertices=False)
    capes = [o for o in scene.objects if o.type == "MESH" and o.data.shape_keys]
    if not capes:
        raise SystemExit(f"{path}: no mesh with shape keys was imported")
    cape = capes[0]
    keys = cape.data.shape_keys
    action = keys.animation_data.action if keys.animation_data else None
    meshes = {o.name: len(o.data.vertices) for o in scene.objects if o.type == "MESH"}
    # A cape skinned to a rig (an export of a moving character): the armature, its bones and the
    # action that poses them.
    armatures = [
        {
            "name": o.name,
            "bones": len(o.data.bones),
            "action": o.animation_data.action.name if o.animation_data and o.animation_data.action else None,
            "frame_range": list(o.animation_data.action.frame_range) if o.animation_data and o.animation_data.action else None,
        }
        for o in scene.objects
        if o.type == "ARMATURE"
    ]
    return {
        "file": path,
        "armatures": armatures,
        "cape": cape.name,
        "rest": rest_positions(cape),
        "meshes": meshes,
        "vertices": len(cape.data.vertices),
        "shape_keys": len(keys.key_blocks) - 1,  # without the Basis
        "action": action.name if action else None,
        "frame_range": list(action.frame_range) if action else None,
        "sample": {"frame": args.frame, "vertex": args.vertex, "position": sample(cape, scene, args.frame, args.vertex)},
    }


def import_any(path):
    if path.lower().endswith(".obj"):
        bpy.ops.wm.obj_import(filepath=path, forward_axis="NEGATIVE_Z", up_axis="Y")
    else:
        bpy.ops.import_scene.gltf(filepath=path, merge_vertices=False)


def rest_positions(obj):
    """World positions of the object's own vertices (the basis, no shape keys or modifiers), in order."""
    return [to_billow(obj.matrix_world @ v.co) for v in obj.data.vertices]


def original_meshes(path, fps):
    fresh_scene(fps)
    import_any(path)
    return {o.name: rest_positions(o) for o in bpy.context.scene.objects if o.type == "MESH"}


def compare_with_original(original, name, positions, rest=True):
    """The original's mesh of the same name (or its only mesh) against the export's rest positions, vertex by vertex
    (with rest=False only the counts: a USD point cache has no rest pose, its mesh is a frame's)."""
    candidates = [k for k in original if k == name or k.startswith(name + ".")] or list(original)
    if len(candidates) != 1 and name not in original:
        raise SystemExit(f"the original has meshes {sorted(original)}; none is named {name}")
    key = name if name in original else candidates[0]
    theirs = original[key]
    out = {"mesh": key, "vertices": len(theirs), "same_count": len(theirs) == len(positions)}
    if out["same_count"] and rest:
        out["max_rest_distance"] = max(
            (sum((a - b) ** 2 for a, b in zip(p, q)) ** 0.5 for p, q in zip(theirs, positions)), default=0.0
        )
    return out


def check_pc2(obj_path, pc2_path, args):
    scene = fresh_scene(args.fps)
    # Billow writes y up; with forward -Z, up Y (the importer's defaults) the importer keeps the
    # vertex coordinates and rotates the object to z up.
    bpy.ops.wm.obj_import(filepath=obj_path, forward_axis="NEGATIVE_Z", up_axis="Y")
    cape = [o for o in scene.objects if o.type == "MESH"][0]
    rest = sample(cape, scene, 0, args.vertex)
    rest_all = rest_positions(cape)
    modifier = cape.modifiers.new("Billow", "MESH_CACHE")
    modifier.cache_format = "PC2"
    modifier.filepath = pc2_path
    # The cache holds the same y-up coordinates as the OBJ's vertices and the object's rotation
    # applies to both, so the modifier's default axes (forward +Y, up +Z: no conversion) are right.
    # Time mode Frame (default): Blender frame f shows sample f; the header's start is not used.
    with open(pc2_path, "rb") as f:
        header = f.read(32)
    import struct

    magic, version, points, start, rate, samples = struct.unpack("<12siiffi", header)
    return {
        "file": pc2_path,
        "cape": cape.name,
        "rest": rest_all,
        "obj_vertices": len(cape.data.vertices),
        "pc2_header": {"magic": magic.rstrip(b"\0").decode(), "version": version, "points": points, "start": start, "sample_rate": rate, "samples": samples},
        "rest_sample": {"vertex": args.vertex, "position": rest},
        "sample": {"frame": args.frame, "vertex": args.vertex, "position": sample(cape, scene, args.frame, args.vertex)},
    }


def check_usd(path, args):
    scene = fresh_scene(args.fps)
    # The importer's defaults: set the scene's frame range from the stage, read UVs and normals.
    bpy.ops.wm.usd_import(filepath=path)
    cached = [o for o in scene.objects if o.type == "MESH" and any(m.type == "MESH_SEQUENCE_CACHE" for m in o.modifiers)]
    if not cached:
        raise SystemExit(f"{path}: no mesh with a Mesh Sequence Cache modifier was imported")
    cape = cached[0]
    modifier = next(m for m in cape.modifiers if m.type == "MESH_SEQUENCE_CACHE")
    positions = evaluated_positions(cape, scene, args.frame)
    return {
        "file": path,
        "cape": cape.name,
        "rest": rest_positions(cape),
        "meshes": {o.name: len(o.data.vertices) for o in scene.objects if o.type == "MESH"},
        "vertices": len(cape.data.vertices),
        "uv_layers": [layer.name for layer in cape.data.uv_layers],
        "modifier": {"type": modifier.type, "object_path": modifier.object_path, "read_data": sorted(modifier.read_data)},
        "frame_range": [scene.frame_start, scene.frame_end],
        "sample": {"frame": args.frame, "vertex": args.vertex, "position": positions[args.vertex]},
        "positions": positions,
    }


def with_original(r, original, rest=True):
    """The report `r` with its rest positions compared against the original's (when one was given) in place of them."""
    positions = r.pop("rest")
    if original is not None:
        r["original"] = compare_with_original(original, r["cape"], positions, rest=rest)
    return r


def print_original(r):
    if "original" in r:
        print(f"     original {r['original']}")


def main():
    args = parse_args()
    print(f"Blender {bpy.app.version_string}")
    report = {"blender": bpy.app.version_string}
    original = original_meshes(args.original, args.fps) if args.original else None
    if args.glb:
        r = check_glb(args.glb, args)
        report["glb"] = with_original(r, original)
        print(f"glb: {r['vertices']} vertices, {r['shape_keys']} shape keys, action {r['action']} frames {r['frame_range']}")
        print(f"     vertex {args.vertex} at frame {args.frame}: {r['sample']['position']}")
        print_original(r)
    if args.pc2:
        if not args.obj:
            raise SystemExit("--pc2 needs --obj (the rest mesh)")
        r = check_pc2(args.obj, args.pc2, args)
        report["pc2"] = with_original(r, original)
        h = r["pc2_header"]
        print(f"obj: {r['obj_vertices']} vertices; pc2: {h['points']} points, {h['samples']} samples from frame {h['start']}")
        print(f"     vertex {args.vertex} at rest {r['rest_sample']['position']}, at frame {args.frame}: {r['sample']['position']}")
        print_original(r)
    if args.usd:
        r = check_usd(args.usd, args)
        report["usd"] = with_original(r, original, rest=False)
        print(f"usd: {r['cape']} {r['vertices']} vertices, {r['modifier']['type']} {r['modifier']['object_path']}, frames {r['frame_range']}")
        print(f"     vertex {args.vertex} at frame {args.frame}: {r['sample']['position']}")
        print_original(r)
    print(json.dumps(report))


main()

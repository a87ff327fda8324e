"""Open a Billow USD export with Pixar's own library (usd-core) and report what it holds.

Runs with the `pxr` module from PyPI (usd-core, Python 3.11):

    python3.11 -m venv ~/.cache/billow/usd-26.11 && ~/.cache/billow/usd-26.11/bin/pip install 'usd-core==26.11'
    ~/.cache/billow/usd-26.11/bin/python scripts/usd-check.py cape.usda [--expected expected.json]

It runs every validator usd-core registers (what `usdchecker` runs) and fails, with exit status 1,
on any error-severity finding, printing each finding. It prints the stage's metadata, the prims,
and for the cape (the first Mesh with time-sampled points) its topology, primvars, customData and
time samples, and checks each sample's authored extent against the extent USD computes from the
points. With --expected (a JSON file: {"prim": "/Billow/Cape", "samples": [{"time": t, "points":
[x, y, z, ...], "normals": [...]}], "st": [s, t, ...]}) it compares the points, normals and st read
back at those time codes with the given values and reports the largest differences. The report is
JSON, on the last line, for a test or a person to read.
"""

import argparse
import json
import sys

from pxr import Gf, Usd, UsdGeom, UsdValidation, Vt


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("file", help="a .usda (or any layer usd-core opens)")
    p.add_argument("--expected", help="JSON of positions, normals and st to compare with")
    return p.parse_args()


def validate(stage):
    registry = UsdValidation.ValidationRegistry()
    context = UsdValidation.ValidationContext(registry.GetOrLoadAllValidators())
    findings = []
    for error in context.Validate(stage):
        if error.HasNoError():
            continue
        findings.append(
            {
                "type": str(error.GetType().displayName),
                "name": str(error.GetName()),
                "validator": error.GetValidator().GetMetadata().name if error.GetValidator() else None,
                "message": error.GetMessage(),
                "sites": [str(site.GetPrim().GetPath()) if site.GetPrim() else str(site.GetLayer()) for site in error.GetSites()],
            }
        )
    return findings


def flat(values):
    return [float(c) for v in values for c in v]


def max_difference(a, b):
    if len(a) != len(b):
        return float("inf")
    return max((abs(x - y) for x, y in zip(a, b)), default=0.0)


def to_plain(value):
    """A customData value (VtDictionary, arrays, Gf types) as JSON-friendly Python."""
    if isinstance(value, dict):
        return {k: to_plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_plain(v) for v in value]
    if isinstance(value, (bool, int, float, str)) or value is None:
        return value
    return str(value)


def winding(mesh, time):
    """Faces whose corner order (right-handed) gives a normal on the side of their authored vertex normals."""
    points = mesh.GetPointsAttr().Get(time)
    normals = mesh.GetNormalsAttr().Get(time)
    indices = mesh.GetFaceVertexIndicesAttr().Get()
    if normals is None or len(normals) != len(points):
        return None
    agree = 0
    faces = len(indices) // 3
    for f in range(faces):
        a, b, c = (points[indices[3 * f + k]] for k in range(3))
        n = Gf.Cross(b - a, c - a)
        average = sum((Gf.Vec3d(normals[indices[3 * f + k]]) for k in range(3)), Gf.Vec3d(0, 0, 0))
        if Gf.Dot(Gf.Vec3d(n), average) > 0:
            agree += 1
    return {"faces": faces, "agree": agree}


def cape_report(stage, mesh, expected):
    points = mesh.GetPointsAttr()
    normals = mesh.GetNormalsAttr()
    extent = mesh.GetExtentAttr()
    times = points.GetTimeSamples()
    st = UsdGeom.PrimvarsAPI(mesh.GetPrim()).GetPrimvar("st")
    counts = mesh.GetFaceVertexCountsAttr().Get()
    xformable = UsdGeom.Xformable(mesh.GetPrim())
    local = xformable.GetLocalTransformation(Usd.TimeCode.Default())
    extent_error = 0.0
    for t in extent.GetTimeSamples():
        authored = extent.Get(t)
        computed = UsdGeom.PointBased.ComputeExtent(points.Get(t))
        extent_error = max(extent_error, max_difference(flat(authored), flat(computed)))
    report = {
        "path": str(mesh.GetPath()),
        "name": mesh.GetPrim().GetName(),
        "points": len(points.Get(times[0])) if times else 0,
        "faces": len(counts),
        "face_vertex_counts": sorted(set(int(c) for c in counts)),
        "face_vertex_indices": len(mesh.GetFaceVertexIndicesAttr().Get()),
        "orientation": mesh.GetOrientationAttr().Get(),
        "subdivision_scheme": mesh.GetSubdivisionSchemeAttr().Get(),
        "double_sided": mesh.GetDoubleSidedAttr().Get(),
        "point_times": [float(t) for t in times],
        "normal_times": [float(t) for t in normals.GetTimeSamples()],
        "extent_times": [float(t) for t in extent.GetTimeSamples()],
        "extent_error": extent_error,
        "normals_interpolation": mesh.GetNormalsInterpolation(),
        "st": {
            "type": str(st.GetTypeName()) if st else None,
            "interpolation": st.GetInterpolation() if st else None,
            "count": len(st.Get()) if st else 0,
        },
        "custom_data": to_plain(mesh.GetPrim().GetCustomData()),
        "loop": to_plain(mesh.GetPrim().GetCustomDataByKey("billow:loop")),
        "xform_op_order": [str(op.GetOpName()) for op in xformable.GetOrderedXformOps()],
        # Row-major, as USD stores it (row vectors: translation in the last row).
        "local_transform": [float(local[r][c]) for r in range(4) for c in range(4)],
        "winding": winding(mesh, times[0]) if times else None,
        "first_last_equal": bool(times) and flat(points.Get(times[0])) == flat(points.Get(times[-1])),
    }
    if expected is not None:
        compared = []
        for sample in expected["samples"]:
            t = sample["time"]
            row = {"time": t, "points": max_difference(flat(points.Get(t)), sample["points"])}
            if "normals" in sample:
                row["normals"] = max_difference(flat(normals.Get(t)), sample["normals"])
            compared.append(row)
        report["compared"] = compared
        if "st" in expected:
            report["st_difference"] = max_difference(flat(st.Get()), expected["st"])
    return report


def main():
    args = parse_args()
    stage = Usd.Stage.Open(args.file)
    if stage is None:
        print(f"usd-check: usd-core cannot open {args.file}", file=sys.stderr)
        sys.exit(1)
    findings = validate(stage)
    errors = [f for f in findings if f["type"] == "Error"]
    for f in findings:
        print(f"{f['type']}: {f['validator']}: {f['message']} {f['sites']}")
    expected = None
    if args.expected:
        with open(args.expected) as f:
            expected = json.load(f)
    layer = stage.GetRootLayer()
    meshes = [UsdGeom.Mesh(p) for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)]
    chosen = expected["prim"] if expected and "prim" in expected else None
    capes = [m for m in meshes if (str(m.GetPath()) == chosen if chosen else m.GetPointsAttr().GetNumTimeSamples() > 0)]
    report = {
        "usd": ".".join(str(v) for v in Usd.GetVersion()),
        "errors": errors,
        "findings": len(findings),
        "stage": {
            "default_prim": stage.GetDefaultPrim().GetName() if stage.GetDefaultPrim() else None,
            "meters_per_unit": UsdGeom.GetStageMetersPerUnit(stage),
            "up_axis": UsdGeom.GetStageUpAxis(stage),
            "time_codes_per_second": stage.GetTimeCodesPerSecond(),
            "frames_per_second": stage.GetFramesPerSecond(),
            "start_time_code": stage.GetStartTimeCode(),
            "end_time_code": stage.GetEndTimeCode(),
            "custom_layer_data": to_plain(layer.customLayerData),
        },
        "prims": [{"path": str(p.GetPath()), "type": p.GetTypeName()} for p in stage.Traverse()],
        "cape": cape_report(stage, capes[0], expected) if capes else None,
    }
    print(f"{len(errors)} validation errors, {len(findings)} findings; {len(report['prims'])} prims")
    print(json.dumps(report))
    if errors:
        sys.exit(1)


main()

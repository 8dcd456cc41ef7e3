# Cross-check of emalive's rig against Blender's own implementation (docs/rig-evaluation.md).
#
#   blender -b --factory-startup --python cross_check.py -- CASE_DIR
#
# CASE_DIR holds cases.json and <case>.ours.f32 from export_rig_case. For every case this
# builds, through bpy, the same NURBS curve (order, endpoint knots, resolution), one empty per
# coil with HOOK modifiers on the curve's points (strength, falloff, hook centre = the coil's bind
# position, bind inverse set explicitly), an armature whose bone chain is our rest chain, a
# SPLINE_IK constraint on its tip bone, and the tongue mesh parented with ARMATURE_ENVELOPE.
# It then
#  1. compares Blender's envelope vertex-group weights with our raw envelope factors;
#  2. replaces the vertex groups by our baked top-4 weights (our renormalised top-4 cut is a
#     deliberate deviation from Blender, which blends every bone that reaches a vertex);
#  3. plays the frames (empties moved to the coil positions), reads the evaluated mesh and the
#     evaluated pose bones, and compares them with ours.
# Results go to CASE_DIR/results.json and stdout. Exit code 0 unless something failed to run;
# the thresholds are the ctest's business. Plain Python (no numpy: Debian's blender may lack it).
import array
import json
import math
import os
import sys
import time

import bpy
from mathutils import Matrix, Vector

FALLOFF = {"none": "NONE", "constant": "CONSTANT", "linear": "LINEAR", "smooth": "SMOOTH",
           "sharp": "SHARP", "root": "ROOT", "sphere": "SPHERE", "inverse_square": "INVERSE_SQUARE"}
XZ = {"none": "NONE", "original": "BONE_ORIGINAL", "inverse": "INVERSE_PRESERVE",
      "volume_preserving": "VOLUME_PRESERVE"}


def link(obj):
    bpy.context.scene.collection.objects.link(obj)
    return obj


def build(case):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    # Curve: NURBS, endpoint knots, our resolution per control point interval.
    cu = bpy.data.curves.new("rig_curve", "CURVE")
    cu.dimensions = "3D"
    cu.resolution_u = case["curve"]["resolution"]
    sp = cu.splines.new("NURBS")
    pts = case["curve"]["points"]
    sp.points.add(len(pts) - 1)
    for i, p in enumerate(pts):
        sp.points[i].co = (p[0], p[1], p[2], p[3])
    sp.order_u = case["curve"]["order"]
    sp.use_endpoint_u = True
    sp.resolution_u = case["curve"]["resolution"]
    curve = link(bpy.data.objects.new("rig_curve", cu))

    # One empty per coil, at its bind position; hooks with explicit centre and bind inverse.
    empties = {}
    for name, p in case["bind_mm"].items():
        e = link(bpy.data.objects.new("coil_" + name, None))
        e.location = p
        empties[name] = e
    bpy.context.view_layer.update()
    for k, h in enumerate(case["hooks"]):
        m = curve.modifiers.new("hook%d_%s" % (k, h["sensor"]), "HOOK")
        m.object = empties[h["sensor"]]
        m.vertex_indices_set(h["points"])
        m.strength = h["strength"]
        m.falloff_type = FALLOFF[h["falloff"]]
        if h["falloff"] != "none":
            m.falloff_radius = h["radius_mm"]
        m.center = h["centre_mm"]
        m.matrix_inverse = Matrix.Translation(Vector(case["bind_mm"][h["sensor"]])).inverted()

    # Armature: our rest chain, connected, roll from our bones' Z axes.
    arm = bpy.data.armatures.new("rig_arm")
    arm_ob = link(bpy.data.objects.new("rig_arm", arm))
    bpy.context.view_layer.objects.active = arm_ob
    bpy.ops.object.mode_set(mode="EDIT")
    env = case["envelope"]
    prev = None
    names = []
    for i, b in enumerate(case["rest_bones"]):
        eb = arm.edit_bones.new("bone%02d" % i)
        eb.head = b["head"]
        eb.tail = b["tail"]
        eb.align_roll(Vector(b["z_axis"]))
        if prev is not None:
            eb.parent = prev
            eb.use_connect = True
        eb.head_radius = env["radius_head_mm"]
        eb.tail_radius = env["radius_tail_mm"]
        eb.envelope_distance = env["falloff_mm"]
        eb.envelope_weight = 1.0
        eb.use_deform = True
        prev = eb
        names.append(eb.name)
    bpy.ops.object.mode_set(mode="OBJECT")
    ch = case["chain"]
    ik = arm_ob.pose.bones[names[-1]].constraints.new("SPLINE_IK")
    ik.target = curve
    ik.chain_count = ch["bones"]
    ik.use_even_divisions = ch["even_divisions"]
    ik.use_chain_offset = False
    ik.use_curve_radius = False
    ik.y_scale_mode = "FIT_CURVE" if ch["stretch"] == "fit_curve" else "NONE"
    ik.xz_scale_mode = XZ[ch["xz_scale"]]
    ik.bulge = ch["bulge"]

    # Tongue mesh, parented with envelope weights.
    v = case["mesh"]["vertices"]
    t = case["mesh"]["triangles"]
    me = bpy.data.meshes.new("tongue")
    me.from_pydata([v[i:i + 3] for i in range(0, len(v), 3)], [], [t[i:i + 3] for i in range(0, len(t), 3)])
    me.update()
    tongue = link(bpy.data.objects.new("tongue", me))
    for o in scene.objects:
        o.select_set(False)
    tongue.select_set(True)
    arm_ob.select_set(True)
    bpy.context.view_layer.objects.active = arm_ob
    bpy.ops.object.parent_set(type="ARMATURE_ENVELOPE")
    return curve, empties, arm_ob, names, tongue


def compare_weights(case, tongue, names):
    nb = len(names)
    raw = case["raw_factors"]
    n = len(tongue.data.vertices)
    index = {tongue.vertex_groups[nm].index: b for b, nm in enumerate(names)}
    worst = 0.0
    for vi, vert in enumerate(tongue.data.vertices):
        got = [0.0] * nb
        for g in vert.groups:
            if g.group in index:
                got[index[g.group]] = g.weight
        for b in range(nb):
            worst = max(worst, abs(got[b] - raw[vi * nb + b]))
    return worst, n


def set_our_weights(case, tongue, names):
    n = len(tongue.data.vertices)
    groups = [tongue.vertex_groups[nm] for nm in names]
    everyone = list(range(n))
    for g in groups:
        g.remove(everyone)
    wb, ww = case["weights"]["bones"], case["weights"]["weights"]
    for vi in range(n):
        for k in range(4):
            w = ww[vi * 4 + k]
            if w > 0.0:
                groups[wb[vi * 4 + k]].add([vi], w, "ADD")


def play(case, case_dir, empties, arm_ob, names, tongue):
    n = len(tongue.data.vertices)
    ours = array.array("f")
    with open(os.path.join(case_dir, case["name"] + ".ours.f32"), "rb") as f:
        ours.frombytes(f.read())
    frames = case["frames"]
    buf = array.array("f", [0.0]) * (3 * n)
    out = array.array("f")
    max_err, sum_err, count, max_bone = 0.0, 0.0, 0, 0.0
    by_bone = [0.0] * len(names)  # largest joint error per bone (head or tail)
    worst_bone_frame = 0
    per_frame = []
    t0 = time.time()
    for fi, coils in enumerate(frames):
        for name, p in coils.items():
            empties[name].location = p
        bpy.context.view_layer.update()
        deps = bpy.context.evaluated_depsgraph_get()
        ev = tongue.evaluated_get(deps)
        m = ev.to_mesh()
        m.vertices.foreach_get("co", buf)
        ev.to_mesh_clear()
        out.extend(buf)
        base = fi * 3 * n
        frame_max = 0.0
        for vi in range(n):
            o = base + 3 * vi
            e = math.sqrt((buf[3 * vi] - ours[o]) ** 2 + (buf[3 * vi + 1] - ours[o + 1]) ** 2 +
                          (buf[3 * vi + 2] - ours[o + 2]) ** 2)
            sum_err += e
            frame_max = max(frame_max, e)
        count += n
        max_err = max(max_err, frame_max)
        per_frame.append(frame_max)
        arm_ev = arm_ob.evaluated_get(deps)
        for b, nm in enumerate(names):
            pb = arm_ev.pose.bones[nm]
            head, tail = case["our_bones"][fi][b]
            e = max((pb.head - Vector(head)).length, (pb.tail - Vector(tail)).length)
            if e > max_bone:
                worst_bone_frame = fi
            max_bone = max(max_bone, e)
            by_bone[b] = max(by_bone[b], e)
    seconds = time.time() - t0
    with open(os.path.join(case_dir, case["name"] + ".blender.f32"), "wb") as f:
        out.tofile(f)
    return {"frames": len(frames), "vertices": n, "max_vertex_error_mm": max_err,
            "mean_vertex_error_mm": sum_err / count, "max_bone_joint_error_mm": max_bone,
            "worst_frame": max(range(len(per_frame)), key=lambda i: per_frame[i]),
            "bone_joint_error_by_bone_mm": by_bone, "worst_bone_frame": worst_bone_frame,
            "play_seconds": seconds}


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 1:
        print("usage: blender -b --factory-startup --python cross_check.py -- CASE_DIR", file=sys.stderr)
        sys.exit(2)
    case_dir = argv[0]
    with open(os.path.join(case_dir, "cases.json")) as f:
        cases = json.load(f)["cases"]
    results = {"blender": bpy.app.version_string, "cases": []}
    for case in cases:
        curve, empties, arm_ob, names, tongue = build(case)
        weight_err, n = compare_weights(case, tongue, names)
        set_our_weights(case, tongue, names)
        r = play(case, case_dir, empties, arm_ob, names, tongue)
        r["name"] = case["name"]
        r["max_envelope_weight_error"] = weight_err
        results["cases"].append(r)
        print("cross_check %s: %d frames x %d vertices: vertex error max %.6f mm, mean %.6f mm; bone joints "
              "max %.6f mm; envelope weights max |diff| %.2e; %.2f s" %
              (r["name"], r["frames"], n, r["max_vertex_error_mm"], r["mean_vertex_error_mm"],
               r["max_bone_joint_error_mm"], weight_err, r["play_seconds"]))
    with open(os.path.join(case_dir, "results.json"), "w") as f:
        json.dump(results, f, indent=1)


try:
    main()
except SystemExit:
    raise
except Exception:
    import traceback
    traceback.print_exc()
    sys.exit(1)

# Blender's Smart UV Project (default options) on an OFF/OBJ mesh, written as an OBJ with the
# input's vertices and faces in order and one vt per face corner, for `mercator metrics`.
# Usage: blender -b --factory-startup --python bench/unwrap_blender.py -- IN.off|IN.obj OUT.obj
# Prints one line `unwrap_blender: {"seconds": ...}`: the time of smart_project alone.
import json
import math
import sys
import time

import bpy


def read_mesh(path):
    verts, faces = [], []
    with open(path) as f:
        if path.lower().endswith(".off"):
            tokens = [t for line in f for t in line.split("#")[0].split()]
            i = 1 if tokens[0].upper() == "OFF" else 0
            nv, nf = int(tokens[i]), int(tokens[i + 1])
            i += 3
            for _ in range(nv):
                verts.append(tuple(float(x) for x in tokens[i:i + 3]))
                i += 3
            for _ in range(nf):
                n = int(tokens[i])
                faces.append(tuple(int(x) for x in tokens[i + 1:i + 1 + n]))
                i += 1 + n
        else:
            for line in f:
                t = line.split()
                if not t:
                    continue
                if t[0] == "v":
                    verts.append(tuple(float(x) for x in t[1:4]))
                elif t[0] == "f":
                    faces.append(tuple(int(c.split("/")[0]) - 1 for c in t[1:]))
    return verts, faces


def main():
    args = sys.argv[sys.argv.index("--") + 1:]
    src, out = args[0], args[1]
    verts, faces = read_mesh(src)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    mesh = bpy.data.meshes.new("input")
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    obj = bpy.data.objects.new("input", mesh)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    start = time.perf_counter()
    bpy.ops.uv.smart_project(angle_limit=math.radians(66.0), island_margin=0.0)
    seconds = time.perf_counter() - start
    bpy.ops.object.mode_set(mode="OBJECT")
    uv = mesh.uv_layers.active.data
    lines = ["# Blender %s Smart UV Project, default options" % bpy.app.version_string]
    lines += ["v %r %r %r" % v for v in verts]
    lines += ["vt %r %r" % (d.uv[0], d.uv[1]) for d in uv]
    for poly in mesh.polygons:
        corners = ["%d/%d" % (mesh.loops[l].vertex_index + 1, l + 1) for l in poly.loop_indices]
        lines.append("f " + " ".join(corners))
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("unwrap_blender: " + json.dumps({"seconds": seconds, "faces": len(mesh.polygons),
                                           "uv_layers": len(mesh.uv_layers)}))


main()

# blender -b --python bench/blender_import_check.py -- OUT.obj: imports an OBJ written by
# `mercator unwrap` (or param / atlas) the way a user would and prints what Blender sees: vertices,
# faces, UV layers, materials with their image textures, and the UV range.
import bpy, sys
bpy.ops.wm.read_factory_settings(use_empty=True)
path = sys.argv[sys.argv.index("--") + 1]
if hasattr(bpy.ops.wm, "obj_import"):
    bpy.ops.wm.obj_import(filepath=path)
else:
    bpy.ops.import_scene.obj(filepath=path)
obj = [o for o in bpy.context.scene.objects if o.type == 'MESH'][0]
me = obj.data
print("RESULT vertices", len(me.vertices), "faces", len(me.polygons), "uv_layers", len(me.uv_layers))
images = [n.image.filepath for m in me.materials if m and m.use_nodes for n in m.node_tree.nodes if n.type == 'TEX_IMAGE' and n.image]
print("RESULT materials", len(me.materials), "images", images)
uv = me.uv_layers.active.data
us = [d.uv[0] for d in uv]; vs = [d.uv[1] for d in uv]
print("RESULT uv range", min(us), max(us), min(vs), max(vs))

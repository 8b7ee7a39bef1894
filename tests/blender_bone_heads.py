"""Run inside Blender's Python (the ``bpy`` package): import a BVH with Blender's
own importer and print every bone's head position per frame as JSON.

Usage: python blender_bone_heads.py FILE.bvh OUT.json
"""

import json
import sys

import bpy


def main(path: str, out: str) -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_anim.bvh(filepath=path, global_scale=1.0, axis_forward="-Z", axis_up="Y",
                            rotate_mode="NATIVE", use_fps_scale=False, update_scene_fps=False,
                            update_scene_duration=True, frame_start=1)
    obj = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    scene = bpy.context.scene
    frames = []
    first, last = (int(round(v)) for v in obj.animation_data.action.frame_range)
    for f in range(first, last + 1):
        scene.frame_set(f)
        frames.append({b.name: list(obj.matrix_world @ b.head) for b in obj.pose.bones})
    with open(out, "w") as fh:
        json.dump({"frames": frames}, fh)


main(sys.argv[1], sys.argv[2])

"""Run inside Blender's Python (the ``bpy`` package): import BVH files with Blender's
own importer and print every bone's head position per frame as JSON.

Usage: python blender_bone_heads.py OUT.json FILE.bvh [FILE.bvh ...]

OUT.json holds ``{"clips": {FILE: [{bone: [x, y, z], ...} per frame]}}`` in
Blender's world frame (Z up).
"""

import json
import sys

import bpy


def bone_heads(path: str) -> list:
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
    return frames


def main(out: str, paths: list) -> None:
    clips = {p: bone_heads(p) for p in paths}
    with open(out, "w") as fh:
        json.dump({"clips": clips}, fh)


main(sys.argv[1], sys.argv[2:])

"""Run inside Blender's Python (the ``bpy`` package): import a USD file with Blender's own
importer and print what came in, per frame, as JSON.

Usage: python blender_usd_read.py OUT.json FILE.usd FIRST LAST [FPS]

With FPS the scene's rate is set to it after the import (the README's
workaround: Blender's importer leaves the scene at 24 fps).

OUT.json holds the scene's frame range and rate after the import and, for
frames FIRST..LAST: every armature's bone heads (world space), every mesh's
evaluated vertices (world space) and its shape keys' values, every point
cloud's positions (world space) and display colours.
"""

import json
import sys

import bpy


def main(out: str, path: str, first: int, last: int, fps: float | None = None) -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.usd_import(filepath=path)
    scene = bpy.context.scene
    if fps is not None:
        scene.render.fps, scene.render.fps_base = round(fps), round(fps) / fps
    result = {"frame_start": scene.frame_start, "frame_end": scene.frame_end, "fps": scene.render.fps,
              "armatures": {}, "meshes": {}, "shape_keys": {}, "clouds": {}, "cloud_colours": {}}
    objects = list(scene.objects)
    for f in range(first, last + 1):
        scene.frame_set(f)
        graph = bpy.context.evaluated_depsgraph_get()
        for o in objects:
            if o.type == "ARMATURE":
                heads = {b.name: list(o.matrix_world @ b.head) for b in o.pose.bones}
                result["armatures"].setdefault(o.name, []).append(heads)
            elif o.type == "MESH":
                ev = o.evaluated_get(graph)
                mw = ev.matrix_world
                result["meshes"].setdefault(o.name, []).append([list(mw @ v.co) for v in ev.data.vertices])
                keys = o.data.shape_keys
                if keys is not None:
                    result["shape_keys"].setdefault(o.name, []).append(
                        {k.name: k.value for k in keys.key_blocks[1:]})
            elif o.type == "POINTCLOUD":
                ev = o.evaluated_get(graph)
                mw = ev.matrix_world
                pos = ev.data.attributes["position"].data
                result["clouds"].setdefault(o.name, []).append([list(mw @ p.vector) for p in pos])
                colour = ev.data.attributes.get("displayColor")
                if colour is not None:
                    result["cloud_colours"].setdefault(o.name, []).append([list(c.color)[:3] for c in colour.data])
    with open(out, "w") as fh:
        json.dump(result, fh)


main(sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), *map(float, sys.argv[5:6]))

"""Run inside Blender's Python (the ``bpy`` package): import a USD file and export the scene again
with Blender's own USD exporter (armature animation, mesh cache, point cache), so rtedit reads USD
that another tool wrote.

Usage: python blender_usd_export.py IN.usd OUT.usdc
"""

import sys

import bpy


def main(src: str, out: str) -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.usd_import(filepath=src)
    scene = bpy.context.scene
    bpy.ops.wm.usd_export(filepath=out, export_animation=True, selected_objects_only=False,
                          export_armatures=True, export_shapekeys=True, export_points=True)
    print(scene.frame_start, scene.frame_end)


main(sys.argv[1], sys.argv[2])

"""GLSL sources of the renderer, shipped as package data (``rtedit.shaders``).

Loaded by name through :mod:`rtedit.render.shaders`; this file only makes
the folder an importable resource package in wheels and editable installs.
"""

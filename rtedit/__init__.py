"""rtedit: realtime playback and editing of motion data by its independent components.

The numeric core (``rtedit.io``, ``rtedit.motion``, ``rtedit.synth`` and the
method packages) never imports moderngl, glfw or imgui_bundle.
"""

__version__ = "0.1.0"

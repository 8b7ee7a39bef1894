"""Face rigs (numeric core, no GL): the built-in ICT face, marker layouts, the marker-to-mesh map."""

from rtedit.face.ict import FaceMesh, load_default_face, load_face
from rtedit.face.layout import LABELS, MarkerLayout, build_layout, default_layout
from rtedit.face.rig import FaceRig

__all__ = ["FaceMesh", "load_default_face", "load_face", "LABELS", "MarkerLayout", "build_layout", "default_layout",
           "FaceRig"]

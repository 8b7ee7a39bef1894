"""The built-in face, shipped as package data (``rtedit.face_assets``).

``ict_face.npz`` is a reduced copy of the ICT-FaceKit generic face (USC
Institute for Creative Technologies, MIT licence: ``ICT-FaceKit-LICENSE.txt``
beside it), made by ``tools/make_face_asset.py``. Loaded by
:func:`rtedit.face.ict.load_default_face`; this file only makes the folder an
importable resource package in wheels and editable installs.
"""

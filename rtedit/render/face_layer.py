"""Faces drawn live: a marker model (or marker takes) on a face rig, deformed on the GPU.

- :class:`FaceModelTrack` (GPU path): ``C`` and the per-vertex bases
  ``G_i`` (:func:`~rtedit.render.face_mesh.face_basis`) go to the GPU
  once; per frame only the ``k`` coefficients and the head's transform
  (one 4x4 matrix) are uploaded, so a weight slider costs nothing that
  depends on the number of markers or vertices. A compute pass writes the
  deformed vertices, a second their normals (area-weighted, from each
  vertex's triangles), both before anything is drawn in the frame.
- :class:`FaceMarkerTrack` (GPU path): marker takes (a file) through the
  rig's map ``V = V0 + W (X - X0)``: ``V0`` and ``W`` (extended to the
  parts) go to the GPU once, each frame the markers' displacements (the
  head's motion taken off first) and the head's transform; a compute pass
  maps them onto the mesh, the normal pass follows.
- ``gpu=False`` on either: the CPU path, the fallback. Positions and
  normals are computed in numpy (:meth:`FaceTrack.mesh_at`,
  :meth:`FaceTrack.normals_at`) and uploaded each frame; no compute shader
  runs. It matches the GPU to float rounding (the tests hold it to 1e-5 of
  the face's size).

The layer draws the skin, the mouth cavity, eyeballs and caps
(:mod:`rtedit.render.face_mesh`) with one program (``face.vert`` /
``face.frag``), the selected component's influence ``|G_i|`` as a heat map
when asked, and the markers as small spheres on the skin.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from rtedit.render.face_mesh import FaceGeometry, face_basis, face_geometry, influence, model_heads
from rtedit.render.layers import Reconstruction
from rtedit.render.tracks import Track, _lerp_rows

SKIN_COLOR = np.array([0.80, 0.56, 0.46])
MARKER_COLOR = np.array([0.30, 0.85, 0.95])
MARKER_SIZE = 0.006  # marker radius, times the face's size
COARSE_BELOW = 200   # views fewer pixels high draw the coarse level (FaceGeometry.coarse): the same at that size
GROUP = 64           # compute invocations per work group (face_deform.comp, face_normals.comp)


@dataclass(eq=False)
class FaceLayer:
    """A face mesh deformed on the GPU (or uploaded from the CPU), with its parts, heat map and markers.

    Attributes
    ----------
    geometry : FaceGeometry
    recon : Reconstruction
        ``C`` and ``G`` (a model), or per-frame head-frame vertices (marker
        takes); its world matrix is the head's transform and the placement.
    gpu : bool
        Deform and compute normals on the GPU; ``False``: the CPU path
        uploads :attr:`cpu_positions` and :attr:`cpu_normals`.
    show_face, show_markers : bool
    heat : ndarray of shape (n_vertices,) or None
        0 to 1 per vertex, painted on the skin (:meth:`set_heat`).
    source : FaceLayer or None
        Another layer whose deformed vertices and normals this one draws
        (no passes of its own): the same face shown twice, with a heat map
        or markers in one view only (:meth:`FaceTrack.alias`).
    """

    geometry: FaceGeometry
    recon: Reconstruction
    gpu: bool = True
    show_face: bool = True
    show_markers: bool = False
    heat: np.ndarray | None = None
    color: np.ndarray = field(default_factory=lambda: SKIN_COLOR.copy())
    marker_color: np.ndarray = field(default_factory=lambda: MARKER_COLOR.copy())
    marker_radius: float = 0.0
    label: str = ""
    cpu_positions: np.ndarray | None = None
    cpu_normals: np.ndarray | None = None
    marker_weights: np.ndarray | None = None  # a marker take's map W (n_vertices, n_markers), float32
    marker_moves: np.ndarray | None = None    # its markers' displacements this frame, (n_markers, 3)
    version: int = 0       # bumped when the CPU path's positions (or the markers' displacements) change
    heat_version: int = 0  # bumped by set_heat
    source: FaceLayer | None = None  # drawn from this layer's deformed mesh (FaceTrack.alias), its own heat and markers

    def __post_init__(self):
        if not self.marker_radius:
            self.marker_radius = MARKER_SIZE * self.geometry.size

    @property
    def height(self) -> float:
        return self.geometry.size  # what labels and framing read as a body's size

    @property
    def size(self) -> float:
        return self.marker_radius

    def set_heat(self, values) -> None:
        """Paint ``values`` (n_vertices,), 0 to 1, on the skin; ``None`` for the skin's own colour."""
        if values is not None:
            values = np.asarray(values, dtype=np.float32).reshape(-1)
            if values.shape != (self.geometry.n_vertices,):
                raise ValueError(f"a heat map needs {self.geometry.n_vertices} values, got {values.shape}")
        self.heat = values
        self.heat_version += 1


@lru_cache(maxsize=4)
def _geometry(rig) -> FaceGeometry:
    return face_geometry(rig)


def geometry_of(rig) -> FaceGeometry:
    """The rig's :func:`~rtedit.render.face_mesh.face_geometry`, made once per rig."""
    return _geometry(rig)


def _quats(rotations: np.ndarray) -> np.ndarray:
    """Unit quaternions (xyzw) of rotation matrices, signs made continuous (for interpolation)."""
    from scipy.spatial.transform import Rotation
    q = Rotation.from_matrix(rotations).as_quat()
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    return q


class FaceTrack(Track):
    """Base of the face tracks: the head's transform per frame, the CPU mirror, the layer.

    Subclasses give :meth:`local_at` (the mesh in the head's frame on the
    CPU) and :meth:`_upload` (what the GPU path sends per frame).
    """

    def _init(self, ctx, geometry: FaceGeometry, recon: Reconstruction, heads, *, gpu: bool, label: str,
              up: str, color, **fields) -> None:
        self.geometry = geometry
        self.up = up
        self.gpu = bool(gpu)
        if heads is None:
            self._head = None
        else:
            heads = np.asarray(heads, dtype=np.float64)
            self._head = (_quats(heads[:, :3, :3]), heads[:, :3, 3].copy())
        kwargs = {} if color is None else {"color": np.asarray(color, dtype=np.float64)}
        self.layer = FaceLayer(geometry, recon, gpu=self.gpu, label=label, **kwargs, **fields)
        self.place((0.0, 0.0, 0.0))
        self.set_frame(0)

    def head_at(self, t: float) -> np.ndarray:
        """The head's transform at frame ``t`` (column vectors, 4x4; quaternions interpolated)."""
        m = np.eye(4)
        if self._head is None:
            return m
        x, y, z, w = _lerp_rows(self._head[0], t) / np.linalg.norm(_lerp_rows(self._head[0], t))
        m[:3, :3] = ((1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
                     (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
                     (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)))
        m[:3, 3] = _lerp_rows(self._head[1], t)
        return m

    def _matrix(self, t: float) -> np.ndarray:
        h = self.head_at(t)
        row = np.eye(4)
        row[:3, :3] = h[:3, :3].T
        row[3, :3] = h[:3, 3]
        return row @ self._placed

    def local_at(self, t: float) -> np.ndarray:
        """Every vertex in the head's frame at frame ``t``, (n_vertices, 3), on the CPU."""
        raise NotImplementedError

    def _upload(self, t: float) -> None:
        raise NotImplementedError

    def set_frame(self, t: float) -> None:
        self.layer.recon.set_world(self._matrix(t))
        if self.gpu:
            self._upload(t)
        else:
            p = self.mesh_at(t)
            self.layer.cpu_positions = p
            self.layer.cpu_normals = self.geometry.normals(p)
            self.layer.version += 1

    def mesh_at(self, t: float) -> np.ndarray:
        """World positions of every vertex at frame ``t``, (n_vertices, 3): the CPU path."""
        return self._world(self.local_at(t), t)[:, :3]

    def normals_at(self, t: float) -> np.ndarray:
        """Unit normals at frame ``t`` (n_vertices, 3), as the GPU computes them, on the CPU."""
        return self.geometry.normals(self.mesh_at(t))

    def markers_at(self, t: float) -> np.ndarray:
        """Head-frame positions of the marker vertices (n_markers, 3)."""
        return self.local_at(t)[self.geometry.marker_vertices]

    def positions_at(self, t: float) -> np.ndarray:
        """The markers' world positions: the face, for framing and labels (not the back of the head)."""
        return self._world(self.markers_at(t), t)[:, :3]

    def alias(self, label: str = "") -> FaceAlias:
        """This face drawn again from the same deformed mesh, with a heat map and markers of its own."""
        return FaceAlias(self, label)


class FaceAlias(Track):
    """A :class:`FaceTrack` drawn a second time: its frame and GPU mesh are the source's (one set of
    compute passes for both), its layer's heat map and markers its own. Release the source's
    reconstruction only (this layer holds the same one)."""

    def __init__(self, source: FaceTrack, label: str = ""):
        self.source = source
        self.n_frames, self.fps, self.up, self.offset = source.n_frames, source.fps, source.up, source.offset
        self.geometry = source.geometry
        src = source.layer
        self.layer = FaceLayer(src.geometry, src.recon, gpu=src.gpu, color=src.color, label=label, source=src)

    def set_frame(self, t: float) -> None:
        self.source.set_frame(t)

    def positions_at(self, t: float) -> np.ndarray:
        return self.source.positions_at(t)

    def influence(self, component: int) -> np.ndarray:
        return self.source.influence(component)

    def show_influence(self, component: int | None) -> None:
        self.layer.set_heat(None if component is None else self.influence(component))


class FaceModelTrack(FaceTrack):
    """A marker model drawn as a face: ``V(t) = C + sum_i c_i(t) G_i``, then the head's transform.

    Parameters
    ----------
    model : MotionICA
        Fitted on marker takes (faces).
    rig : FaceRig, optional
        Default the built-in face (:meth:`FaceRig.default`).
    take : int, optional
        Play the rows of this joined take only, with its head motion; default every row.
    components : sequence of int, optional
        Show only these components (a component face); default all.
    weights, offsets : ndarray of shape (k,), optional
        Live edits: ``c = weights * u(t) + offsets``.
    sources : ndarray of shape (n_frames, k), optional
        Sources to play (edited ones) over the rows played; default the model's.
    head : bool
        Put the head's motion back (default); ``False`` keeps the head still.
    gpu : bool
        ``False``: the CPU path (positions and normals from numpy each frame).
    """

    def __init__(self, ctx, model, rig=None, *, take: int | None = None, components=None, weights=None, offsets=None,
                 sources=None, head: bool = True, gpu: bool = True, label: str = "", color=None, up: str = "y"):
        from rtedit.face.rig import FaceRig
        rig = FaceRig.default() if rig is None else rig
        self.model, self.rig = model, rig
        self.k = model.n_components_
        fd = model.data_
        rows = slice(0, fd.n_frames) if take is None else slice(*fd.frame_ranges[int(take)])
        self.sources = model.sources_[rows] if sources is None else np.asarray(sources, dtype=np.float64)
        self.n_frames, self.fps = self.sources.shape[0], fd.fps
        self.weights = np.ones(self.k) if weights is None else np.asarray(weights, dtype=np.float64)
        self.offsets = np.zeros(self.k) if offsets is None else np.asarray(offsets, dtype=np.float64)
        self.mask = np.zeros(self.k)
        self.mask[list(range(self.k)) if components is None else list(components)] = 1.0
        geometry, self.mean, self.basis = _model_basis(model, rig)
        self._flat_basis = self.basis.reshape(-1, self.k)
        mk = geometry.marker_vertices
        self._marker_basis = (self.mean[mk], self.basis[mk].reshape(-1, self.k))
        recon = Reconstruction(ctx, self.mean, self.basis) if gpu else Reconstruction(ctx, np.zeros((1, 3)))
        heads = model_heads(model)[rows] if head else None
        self._init(ctx, geometry, recon, heads, gpu=gpu, label=label, up=up, color=color)

    def coefficients(self, t: float) -> np.ndarray:
        """``c(t) = mask * (weights * u(t) + offsets)``, shape (k,)."""
        return self.mask * (self.weights * _lerp_rows(self.sources, t) + self.offsets)

    def influence(self, component: int) -> np.ndarray:
        """``|G_i|`` per vertex for ``component``, 0 to 1 (its largest at a marker is 1), (n_vertices,)."""
        return influence(self.basis[:, :, [int(component)]], self.geometry.marker_vertices)[:, 0]

    def show_influence(self, component: int | None) -> None:
        """Paint ``component``'s influence on the face (``None``: the skin)."""
        self.layer.set_heat(None if component is None else self.influence(component))

    def local_at(self, t: float) -> np.ndarray:
        return self.mean + (self._flat_basis @ self.coefficients(t)).reshape(-1, 3)

    def markers_at(self, t: float) -> np.ndarray:
        mean, basis = self._marker_basis
        return mean + (basis @ self.coefficients(t)).reshape(-1, 3)

    def _upload(self, t: float) -> None:
        self.layer.recon.set_frame(self.coefficients(t))


@lru_cache(maxsize=8)
def _model_basis(model, rig) -> tuple:
    """:func:`face_basis` once per (model, rig): the cells of a grid of faces share it."""
    return face_basis(model, rig, geometry_of(rig))


class FaceMarkerTrack(FaceTrack):
    """Marker takes (a file) drawn as a face through a rig's map.

    The head's rigid motion is fitted on the stable markers (the ``stable``
    region, else the least-moving markers) against the rig's rest markers,
    taken off, and put back as the per-frame transform, so the eyeballs and
    the cavity follow the head; the mesh in the head's frame is
    ``V0 + W (X - X0)``, on the GPU from the markers' displacements each
    frame (``V0`` and ``W`` uploaded once), on the CPU for the CPU path.

    Parameters
    ----------
    points : PointMotion
        Markers in the rig's frame and unit (:meth:`FaceRig.retarget` first
        for another face's), matched by name when the rig's names are all there.
    rig : FaceRig
    head : bool
        Fit and put back the head's motion (default); ``False``: the
        markers as they are (eyeballs and cavity at rest).
    """

    def __init__(self, ctx, points, rig, *, head: bool = True, gpu: bool = True, label: str = "", color=None,
                 up: str = "y"):
        from rtedit.decompose.features import fill_gaps
        self.rig = rig
        self.n_frames, self.fps = points.n_frames, points.fps
        x = fill_gaps(rig._reorder(points) if hasattr(points, "positions") else np.asarray(points, dtype=np.float64))
        heads = None
        if head:
            heads, x = _head_motion(points, rig, x)
        self.markers = x
        geometry = geometry_of(rig)
        self._n = geometry.n_vertices
        weights = None
        if gpu:
            rest, weights = _extended_map(rig, geometry)
            recon = Reconstruction(ctx, rest)
        else:
            recon = Reconstruction(ctx, np.zeros((1, 3)))
        self._init(ctx, geometry, recon, heads, gpu=gpu, label=label, up=up, color=color, marker_weights=weights)

    def local_at(self, t: float) -> np.ndarray:
        return self.geometry.extend(self.rig.map.apply(_lerp_rows(self.markers, t)))

    def markers_at(self, t: float) -> np.ndarray:
        return _lerp_rows(self.markers, t)

    def _upload(self, t: float) -> None:
        layer = self.layer
        moves = _lerp_rows(self.markers, t) - self.rig.rest_markers
        if layer.marker_moves is None or not np.array_equal(moves, layer.marker_moves):
            layer.marker_moves = moves
            layer.version += 1


@lru_cache(maxsize=4)
def _extended_map(rig, geometry: FaceGeometry) -> tuple:
    """``V0`` and ``W`` of a rig extended to the parts, (n_vertices, 3) and float32 (n_vertices, n_markers)."""
    w = rig.weights
    return geometry.extend(rig.vertices), np.ascontiguousarray(np.concatenate([w, geometry.extra @ w]), dtype="f4")


def _head_motion(points, rig, x: np.ndarray) -> tuple:
    """(heads (F, 4, 4) or None, markers in the head's frame) for marker takes in the rig's order."""
    from dataclasses import replace

    from rtedit.errors import MotionError
    from rtedit.face.head_motion import STABLE_REGION, estimate_head_motion
    from rtedit.face.regions import face_regions
    from rtedit.motion.point_motion import PointMotion
    regions = face_regions(rig.marker_names)
    if not regions.get(STABLE_REGION) and hasattr(points, "regions"):
        names = tuple(points.names)
        stable = [names[i] for i in points.regions.get(STABLE_REGION, ())]
        regions = {STABLE_REGION: tuple(rig.marker_names.index(n) for n in stable if n in rig.marker_names)}
    ordered = PointMotion(x, float(getattr(points, "fps", 30.0)), rig.marker_names,
                          {k: v for k, v in regions.items() if v}, "unknown", "markers")
    try:
        from rtedit.face.head_motion import stable_markers
        idx = stable_markers(ordered)
        hm = estimate_head_motion(replace(ordered, regions={STABLE_REGION: idx}),
                                  reference=rig.rest_markers[list(idx)])
    except MotionError:
        return None, x
    heads = np.tile(np.eye(4), (hm.n_frames, 1, 1))
    heads[:, :3, :3], heads[:, :3, 3] = hm.rotations, hm.translations
    return heads, hm.remove(x)


# --------------------------------------------------------------------------- drawing (called by the Renderer)

class _FaceGpu:
    """A layer's GPU objects by name (the cache's tuple holds and releases them), what was last uploaded of
    its CPU data (versions), and its parts' draws; releasing it releases nothing."""

    def __init__(self, **objects):
        self.__dict__.update(objects)
        self.version = -1
        self.heat_version = -1
        self.inputs = None  # what the compute passes last ran on

    def release(self) -> None:
        pass


def _gpu(renderer, layer: FaceLayer) -> tuple:
    """The layer's buffers and vertex arrays (one per material, over its range of triangles), made once.

    An alias (:attr:`FaceLayer.source`) makes only its heat buffer and vertex arrays; it draws the
    source's vertices, normals and triangles (forget the alias with its source).
    """
    def make():
        ctx, g = renderer.ctx, layer.geometry
        n = g.n_vertices
        heat = ctx.buffer(np.zeros(n, dtype="f4").tobytes())
        if layer.source is not None:
            src = _gpu(renderer, layer.source)
            positions, normals, index, coarse, offsets, incident, aux = (
                src.positions, src.normals, src.index, src.coarse, src.offsets, src.incident, src.aux)
            own = ()
        else:
            positions, normals = ctx.buffer(reserve=16 * n), ctx.buffer(reserve=16 * n)
            index = ctx.buffer(g.triangles.astype("i4").tobytes())
            coarse = ctx.buffer(g.coarse.astype("i4").tobytes()) if g.coarse is not None else index
            offsets, incident = ctx.buffer(g.incident_offsets.tobytes()), ctx.buffer(g.incident.tobytes())
            aux = ctx.buffer(g.aux.astype("f4").tobytes())
            own = (positions, normals, index, offsets, incident, aux) + ((coarse,) if coarse is not index else ())
        levels = ([], [])  # the full mesh's parts, the coarse level's
        for parts, ranges, triangles in ((levels[0], g.ranges, index),
                                         (levels[1], g.coarse_ranges or g.ranges, coarse)):
            for material, first, count in ranges:
                prog = renderer.shaders.program("face.vert", "face.frag", defines={"MATERIAL": material})
                content = [(aux, "3f", "in_aux")] if "in_aux" in prog else []
                vao = ctx.vertex_array(prog, content, index_buffer=triangles, index_element_size=4)
                parts.append((vao, 3 * first, 3 * count))
        markers = ctx.buffer(g.marker_vertices.astype("i4").tobytes())
        dots = ctx.vertex_array(renderer.shaders.program("face_markers.vert", "sphere.frag"),
                                [(renderer._quad, "2f", "in_corner"), (markers, "i/i", "in_vertex")])
        dots.instances = len(g.marker_vertices)
        weights = moves = None
        if layer.marker_weights is not None and layer.source is None:  # a marker take's map, uploaded once; its displacements each frame
            w = layer.marker_weights
            packed = np.zeros((n, -(-w.shape[1] // 4) * 4), dtype="f4")  # four markers to a vec4
            packed[:, :w.shape[1]] = w
            weights = ctx.buffer(packed.tobytes())
            moves = ctx.buffer(reserve=12 * packed.shape[1])
        state = _FaceGpu(positions=positions, normals=normals, heat=heat, index=index, coarse=coarse,
                         offsets=offsets, incident=incident, aux=aux, dots=dots, levels=levels, weights=weights,
                         moves=moves)
        return (*own, heat, markers, dots, weights, moves, *(p[0] for parts in levels for p in parts), state)
    return renderer._gpu.get(layer, "face", make)[-1]


def prepare(renderer, layer: FaceLayer) -> None:
    """The compute half, before anything of the frame is drawn: deform and normals (or the CPU path's upload).

    The passes run only when their inputs changed (the coefficients, the head's transform and
    placement, a marker take's displacements): a paused view costs them nothing.
    """
    state = _gpu(renderer, layer)
    n = layer.geometry.n_vertices
    if layer.source is not None:  # the source's passes (they run once a frame, whichever view asks first)
        prepare(renderer, layer.source)
        inputs = state.inputs
    else:
        inputs = (layer.recon.coeffs.tobytes(), layer.recon.world.tobytes(), layer.version) if layer.gpu else None
    if layer.source is not None or (layer.gpu and inputs == state.inputs):
        pass  # nothing moved since the last passes (paused, or the same frame in another view): they stand
    elif layer.gpu:
        state.inputs = inputs
        if state.weights is not None:  # marker takes: V0 + W (X - X0)
            quads = state.weights.size // (16 * n)
            if state.version != layer.version and layer.marker_moves is not None:
                moves = np.zeros((4 * quads, 3), dtype="f4")
                moves[:len(layer.marker_moves)] = layer.marker_moves
                state.moves.write(np.ascontiguousarray(moves.reshape(quads, 4, 3).transpose(0, 2, 1)))
                state.version = layer.version
            deform = renderer.shaders.compute("face_map.comp")
            state.weights.bind_to_storage_buffer(9)
            state.moves.bind_to_storage_buffer(10)
            deform["n_quads"].value = quads
        else:  # a model: C + sum_i c_i G_i
            deform = renderer.shaders.compute("face_deform.comp")
        layer.recon.bind(deform)
        state.positions.bind_to_storage_buffer(3)
        deform.run((n + GROUP - 1) // GROUP)
        renderer.ctx.memory_barrier()
        shade = renderer.shaders.compute("face_normals.comp")
        state.normals.bind_to_storage_buffer(4)
        state.offsets.bind_to_storage_buffer(7)
        state.incident.bind_to_storage_buffer(8)
        shade["n_vertices"].value = n
        shade.run((n + GROUP - 1) // GROUP)
        renderer.ctx.memory_barrier()
    elif state.version != layer.version and layer.cpu_positions is not None:  # the CPU path
        data = np.zeros((n, 4), dtype="f4")
        data[:, :3] = layer.cpu_positions
        data[:, 3] = 1.0
        state.positions.write(data)
        data[:, :3] = layer.cpu_normals
        data[:, 3] = 0.0
        state.normals.write(data)
        state.version = layer.version
    if state.heat_version != layer.heat_version:
        if layer.heat is not None:
            state.heat.write(np.asarray(layer.heat, dtype="f4"))
        state.heat_version = layer.heat_version


def draw(renderer, layer: FaceLayer, vp: bytes, eye) -> None:
    """Draw the face (and its markers) with the deformed vertices :func:`prepare` left on the GPU.

    A closed face (:attr:`FaceGeometry.closed`) is drawn with its back faces culled; in a viewport
    fewer than :data:`COARSE_BELOW` pixels high, its coarse level (:attr:`FaceGeometry.coarse`).
    """
    state = _gpu(renderer, layer)
    mgl = renderer.moderngl
    state.positions.bind_to_storage_buffer(3)
    state.normals.bind_to_storage_buffer(4)
    if layer.show_face:
        state.heat.bind_to_storage_buffer(5)
        if layer.geometry.closed:
            renderer.ctx.enable(mgl.CULL_FACE)
        for vao, first, count in state.levels[renderer.ctx.viewport[3] < COARSE_BELOW]:
            prog = vao.program
            prog["view_projection"].write(vp)
            prog["camera_position"].value = eye
            for name, value in (("skin_color", tuple(float(c) for c in layer.color)),
                                ("forward_rest", tuple(float(c) for c in layer.geometry.forward)),
                                ("use_heat", layer.heat is not None)):
                if name in prog:
                    prog[name].value = value
            vao.render(mgl.TRIANGLES, vertices=count, first=first)
        renderer.ctx.disable(mgl.CULL_FACE)
    if layer.show_markers:
        dots = state.dots
        prog = dots.program
        prog["view_projection"].write(vp)
        prog["camera_position"].value = eye
        prog["camera_right"].value, prog["camera_up"].value = renderer._billboard_axes
        prog["radius"].value = float(layer.marker_radius)
        prog["marker_color"].value = tuple(float(c) for c in layer.marker_color)
        dots.render(mgl.TRIANGLES)


def read_back(renderer, layer: FaceLayer) -> tuple:
    """(positions, normals) of every vertex as the GPU holds them after :func:`prepare`, (n_vertices, 3) each."""
    prepare(renderer, layer)
    state = _gpu(renderer, layer)
    n = layer.geometry.n_vertices
    p = np.frombuffer(state.positions.read(), dtype="f4").reshape(n, 4)[:, :3].astype(np.float64)
    q = np.frombuffer(state.normals.read(), dtype="f4").reshape(n, 4)[:, :3].astype(np.float64)
    return p, q

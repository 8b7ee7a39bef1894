"""The renderer: draws a scene of layers into a framebuffer it is given.

It takes ``(ctx, framebuffer)`` and never knows whether the context is
headless or an editor window's. Antialiasing lives in the framebuffer's
:class:`~rtedit.render.target.Target`. Every GPU object it makes is kept in
one :class:`~rtedit.render.gpu_cache.GpuCache`: made once per layer (or once
for all layers), released with the layer by :meth:`Renderer.forget`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtedit.render import face_layer
from rtedit.render.camera import Camera
from rtedit.render.face_layer import FaceLayer
from rtedit.render.geometry import cylinder, ground_marker, indexed, quad
from rtedit.render.gpu_cache import GpuCache
from rtedit.render.layers import MeshLayer, PointCloudLayer, SkeletonLayer
from rtedit.render.shaders import ShaderLibrary

BACKGROUND = (0.115, 0.125, 0.145)
SPLAT_ABOVE = 20_000  # points; larger clouds are splatted by a compute shader
MARKER_LIFT = 0.003  # of the body height: a ground root's marker above the ground grid (no depth fight)


@dataclass
class Scene:
    """Layers seen through one camera, with an optional ground grid.

    Attributes
    ----------
    layers : list of SkeletonLayer, PointCloudLayer, MeshLayer or FaceLayer
    camera : Camera
    ground : bool
        Draw the ground grid and the characters' shadows on it.
    ground_height : float
        The ground's Y, in world units.
    grid_step : float
        Grid line spacing, in world units.
    background : (r, g, b)
        The clear colour, 0 to 1.
    extent : float
        The ground's half size around the camera target, in world units.
    """

    layers: list
    camera: Camera
    ground: bool = True
    ground_height: float = 0.0
    grid_step: float = 1.0
    background: tuple = BACKGROUND
    extent: float = 10.0


class Renderer:
    """Draws :class:`Scene` objects with one shader library per context.

    Parameters
    ----------
    ctx : moderngl.Context
        Headless or a window's; the renderer makes no context of its own.
    """

    def __init__(self, ctx):
        import moderngl
        self.ctx = ctx
        self.moderngl = moderngl
        self.shaders = ShaderLibrary(ctx)
        cyl_p, cyl_n = cylinder(18)
        cyl, cyl_index = indexed(np.concatenate([cyl_p, cyl_n], axis=1))
        self._cylinder = (ctx.buffer(cyl.tobytes()), ctx.buffer(cyl_index.tobytes()))
        self._quad = ctx.buffer(quad().tobytes())
        self._marker = ctx.buffer(np.concatenate(ground_marker(), axis=1).tobytes())
        # A complete framebuffer to bind when nothing is drawn (a standalone context has no
        # default one, and transform feedback still needs a complete framebuffer bound).
        self._idle_color = ctx.renderbuffer((1, 1))
        self._idle = ctx.framebuffer(color_attachments=[self._idle_color])
        self._gpu = GpuCache()
        self._splat_empty = None

    def _skeleton_gpu(self, layer: SkeletonLayer) -> tuple:
        """The layer's bone, joint, shadow and ground-marker vertex arrays, made once.

        Bones are ``None`` without bones, the marker without a ground root.
        """
        return self._gpu.get(layer, "skeleton", lambda: self._make_skeleton(layer))[:4]

    def _make_skeleton(self, layer: SkeletonLayer) -> tuple:
        """Vertex arrays over instance buffers of the layer's bones, joints and marker, instance counts set."""
        ctx = self.ctx
        bone, joint = layer.instance_data()
        bones, joints = ctx.buffer(bone.tobytes()), ctx.buffer(joint.tobytes())
        bone_vao = None
        if len(bone):
            bone_vao = ctx.vertex_array(
                self.shaders.program("bones.vert", "lit.frag"),
                [(self._cylinder[0], "3f 3f", "in_position", "in_normal"),
                 (bones, "2i4 2f4 3f4/i", "in_joints", "in_radii", "in_color")],
                index_buffer=self._cylinder[1], index_element_size=4)
            bone_vao.instances = len(bone)
        joint_vao = ctx.vertex_array(self.shaders.program("joints.vert", "sphere.frag"),
                                     [(self._quad, "2f", "in_corner"),
                                      (joints, "i4 f4 3f4/i", "in_joint", "in_radius", "in_color")])
        shadow_vao = ctx.vertex_array(self.shaders.program("shadow.vert", "shadow.frag"),
                                      [(self._quad, "2f", "in_corner"),
                                       (joints, "i4 f4 12x/i", "in_joint", "in_radius")])
        joint_vao.instances = shadow_vao.instances = len(joint)
        marker_vao = markers = None
        if layer.ground_root is not None:
            # The bone program with a flat shape over a zero-length bone: it reads the ground
            # root's point from the same reconstruction as the joints (see _ground_marker).
            markers = ctx.buffer(layer.marker_data().tobytes())
            marker_vao = ctx.vertex_array(
                self.shaders.program("bones.vert", "lit.frag"),
                [(self._marker, "3f 3f", "in_position", "in_normal"),
                 (markers, "2i4 2f4 3f4/i", "in_joints", "in_radii", "in_color")])
            marker_vao.instances = 1
        return bone_vao, joint_vao, shadow_vao, marker_vao, bones, joints, markers

    def _shared_vao(self, purpose: str, program, content: list | None = None):
        """One vertex array for ``program`` that every layer uses (``content`` none: the shader fetches)."""
        return self._gpu.get(self, purpose, lambda: (self.ctx.vertex_array(program, content or []),))[0]

    def splat(self, scene: Scene, viewport) -> None:
        """Run the compute half of ``scene`` before any drawing of the frame: large point clouds, faces."""
        aspect = viewport[2] / max(viewport[3], 1)
        vp = None
        for layer in scene.layers:
            if isinstance(layer, PointCloudLayer) and layer.recon.n_points > SPLAT_ABOVE:
                vp = vp or scene.camera.view_projection(aspect).astype("f4").tobytes()
                self._splat_compute(layer, vp, viewport)
            elif isinstance(layer, FaceLayer):
                face_layer.prepare(self, layer)
            elif hasattr(layer, "prepare"):  # a layer with compute work of its own (particle sprites)
                layer.prepare(self, scene.camera, viewport)

    def idle(self) -> None:
        """Bind the renderer's own 1x1 framebuffer (before releasing a target that is bound)."""
        self._idle.use()

    def forget(self, layer) -> None:
        """Release the GPU objects made for ``layer`` (its reconstruction stays the caller's)."""
        self._gpu.release(layer)

    def release(self) -> None:
        """Release every GPU object the renderer made: every layer's, the shared ones, the programs.

        The context's default framebuffer is left bound: moderngl binds the last
        bound framebuffer again after making one, which must not be a released one.
        """
        self.ctx.detect_framebuffer(0).use()
        self._gpu.release_all()
        for obj in (*self._cylinder, self._quad, self._marker, self._idle, self._idle_color):
            obj.release()
        self.shaders.release()

    def render(self, scene: Scene, framebuffer, viewport: tuple[int, int, int, int] | None = None,
               clear: bool = True, prepared: bool = False) -> None:
        """Draw ``scene``; ``prepared`` when :meth:`splat` already ran for it this frame."""
        ctx = self.ctx
        framebuffer.use()
        if viewport is None:
            viewport = (0, 0) + tuple(framebuffer.size)
        ctx.viewport = viewport
        if clear:
            ctx.scissor = viewport
            ctx.clear(*scene.background, 1.0, depth=1.0)
            ctx.scissor = None
        aspect = viewport[2] / max(viewport[3], 1)
        vp = scene.camera.view_projection(aspect).astype("f4").tobytes()
        view = scene.camera.view()
        self._billboard_axes = (tuple(float(v) for v in view[:3, 0]), tuple(float(v) for v in view[:3, 1]))
        eye = tuple(float(v) for v in scene.camera.position)
        if not prepared:
            self.splat(scene, viewport)
            framebuffer.use()
            ctx.viewport = viewport
        ctx.enable(self.moderngl.DEPTH_TEST)
        if scene.ground:
            self._ground(scene, vp)
            for layer in scene.layers:
                if isinstance(layer, SkeletonLayer):
                    self._shadows(layer, scene, vp)
                    self._ground_marker(layer, scene, vp, eye)
        for layer in scene.layers:
            if isinstance(layer, SkeletonLayer):
                self._skeleton(layer, vp, eye)
            elif isinstance(layer, PointCloudLayer):
                self._points(layer, vp, scene.camera, viewport)
            elif isinstance(layer, MeshLayer):
                self._mesh(layer, vp, eye)
            elif isinstance(layer, FaceLayer):
                face_layer.draw(self, layer, vp, eye)
            else:  # a layer that draws itself (particle sprites, trails)
                layer.draw(self, vp, scene.camera, viewport)
        ctx.disable(self.moderngl.DEPTH_TEST)

    def _ground(self, scene: Scene, vp: bytes) -> None:
        prog = self.shaders.program("ground.vert", "ground.frag")
        target = scene.camera.target
        prog["view_projection"].write(vp)
        prog["ground_center"].value = (float(target[0]), float(scene.ground_height), float(target[2]))
        prog["ground_size"].value = float(scene.extent)
        prog["grid_step"].value = float(scene.grid_step)
        prog["ground_color"].value = (0.20, 0.215, 0.24)
        prog["line_color"].value = (0.36, 0.38, 0.42)
        self._blend_over()
        self._shared_vao("ground", prog, [(self._quad, "2f", "in_corner")]).render(self.moderngl.TRIANGLES)
        self.ctx.disable(self.moderngl.BLEND)

    def _blend_over(self) -> None:
        """Blend colour over what is drawn, keeping the image opaque (the editor shows it blended)."""
        mgl = self.moderngl
        self.ctx.enable(mgl.BLEND)
        self.ctx.blend_func = mgl.SRC_ALPHA, mgl.ONE_MINUS_SRC_ALPHA, mgl.ONE, mgl.ONE_MINUS_SRC_ALPHA

    def _shadows(self, layer: SkeletonLayer, scene: Scene, vp: bytes) -> None:
        vao = self._skeleton_gpu(layer)[2]
        prog = vao.program
        layer.recon.bind(prog)
        prog["view_projection"].write(vp)
        prog["ground_height"].value = float(scene.ground_height)
        self._blend_over()
        self.ctx.depth_mask = False
        vao.render(self.moderngl.TRIANGLES)
        self.ctx.depth_mask = True
        self.ctx.disable(self.moderngl.BLEND)

    def _ground_marker(self, layer: SkeletonLayer, scene: Scene, vp: bytes, eye) -> None:
        """A game rig's ground root as a flat marker on the ground, under where the root is this frame.

        The layer's world matrix is followed by a flattening onto the ground
        plane (row vectors: Y becomes the ground height, lifted a little off
        the grid), so the root's X and Z come from the reconstruction as every
        joint's do, on the CPU and the GPU path alike.
        """
        vao = self._skeleton_gpu(layer)[3]
        if vao is None:
            return
        prog = vao.program
        layer.recon.bind(prog)
        flat = np.eye(4)
        flat[1, 1] = 0.0
        flat[3, 1] = scene.ground_height + MARKER_LIFT * layer.height
        prog["world"].write((layer.recon.world.astype(np.float64) @ flat).astype("f4"))
        prog["view_projection"].write(vp)
        prog["camera_position"].value = eye
        vao.render(self.moderngl.TRIANGLES)

    def _skeleton(self, layer: SkeletonLayer, vp: bytes, eye) -> None:
        for vao in self._skeleton_gpu(layer)[:2]:
            if vao is None:
                continue
            prog = vao.program
            layer.recon.bind(prog)
            prog["view_projection"].write(vp)
            prog["camera_position"].value = eye
            if "camera_right" in prog:
                prog["camera_right"].value, prog["camera_up"].value = self._billboard_axes
            vao.render(self.moderngl.TRIANGLES)

    def _splat_compute(self, layer: PointCloudLayer, vp: bytes, viewport) -> None:
        """Large clouds, first half: splat every point into an image with a compute shader.

        Runs before anything else is drawn in the frame: a dispatch after draws
        makes llvmpipe finish those draws first.
        """
        ctx = self.ctx
        size = (int(viewport[2]), int(viewport[3]))
        image = self._splat_image(layer, size)
        if self._splat_empty is None or len(self._splat_empty) != 4 * size[0] * size[1]:
            self._splat_empty = np.full(size[0] * size[1], 0xFFFFFFFF, dtype=np.uint32).tobytes()
        splat = self.shaders.compute("splat.comp")
        image.write(self._splat_empty)  # an upload clears faster than a compute pass here
        image.bind_to_image(0, read=True, write=True)
        layer.recon.bind(splat)
        splat["view_projection"].write(vp)
        splat["viewport_size"].value = size
        splat["height_low"].value, splat["height_high"].value = (float(v) for v in layer.height_range)
        splat.run((layer.recon.n_points + 255) // 256)
        ctx.memory_barrier()

    def _splat_image(self, layer: PointCloudLayer, size: tuple[int, int]):
        """The layer's splat image (one uint32 depth-and-height key a pixel), remade when the size changes."""
        def make():
            image = self.ctx.texture(size, 1, dtype="u4")
            image.filter = (self.ctx.NEAREST, self.ctx.NEAREST)
            return (image,)
        return self._gpu.get(layer, "splat", make, version=size)[0]

    def _splat_composite(self, layer: PointCloudLayer, camera: Camera, viewport) -> None:
        """Large clouds, second half: composite the splat image into the scene with depth."""
        size = (int(viewport[2]), int(viewport[3]))
        self._splat_image(layer, size).use(0)
        prog = self.shaders.program("fullscreen.vert", "splat.frag")
        prog["splat"].value = 0
        prog["viewport_origin"].value = (int(viewport[0]), int(viewport[1]))
        # Splat size in pixels at the cloud's distance (the camera's target).
        pixels = layer.size / (2 * np.tan(np.radians(camera.fov) / 2) * camera.distance) * size[1]
        prog["splat_radius"].value = int(np.clip(round(pixels / 2), 0, 1))  # 3-pixel discs at most: each tap costs
        prog["color_low"].value = tuple(float(c) for c in layer.color_low)
        prog["color_high"].value = tuple(float(c) for c in layer.color_high)
        self._shared_vao("splat", prog).render(vertices=3)

    def _points(self, layer: PointCloudLayer, vp: bytes, camera: Camera, viewport) -> None:
        if layer.recon.n_points > SPLAT_ABOVE:
            self._splat_composite(layer, camera, viewport)
            return
        prog = self.shaders.program("points.vert", "points.frag")
        layer.recon.bind(prog)
        prog["view_projection"].write(vp)
        prog["point_size"].value = float(layer.size)
        prog["viewport_height"].value = float(viewport[3])
        prog["focal"].value = float(1.0 / np.tan(np.radians(camera.fov) / 2))
        prog["color_low"].value = tuple(float(c) for c in layer.color_low)
        prog["color_high"].value = tuple(float(c) for c in layer.color_high)
        prog["height_low"].value, prog["height_high"].value = (float(v) for v in layer.height_range)
        self.ctx.enable(self.moderngl.PROGRAM_POINT_SIZE)
        self._shared_vao("points", prog).render(self.moderngl.POINTS, vertices=layer.recon.n_points)
        self.ctx.disable(self.moderngl.PROGRAM_POINT_SIZE)

    def _mesh(self, layer: MeshLayer, vp: bytes, eye) -> None:
        vao, rings, _ = self._gpu.get(layer, "mesh", lambda: self._make_mesh(layer))
        prog = vao.program
        layer.recon.bind(prog)
        rings.bind_to_storage_buffer(2)
        prog["view_projection"].write(vp)
        prog["camera_position"].value = eye
        prog["ring_size"].value = int(layer.ring_size)
        prog["mesh_color"].value = tuple(float(c) for c in layer.color)
        vao.render(self.moderngl.TRIANGLES)

    def _make_mesh(self, layer: MeshLayer) -> tuple:
        """An indexed vertex array over the layer's triangles, and its one-rings' buffer."""
        triangles = np.asarray(layer.triangles, dtype="i4")
        rings, index = self.ctx.buffer(layer.rings.astype("i4").tobytes()), self.ctx.buffer(triangles.tobytes())
        vao = self.ctx.vertex_array(self.shaders.program("mesh.vert", "lit.frag"), [],
                                    index_buffer=index, index_element_size=4)
        vao.vertices = triangles.size
        return vao, rings, index

    def capture(self, recon) -> np.ndarray:
        """Read back what the GPU reconstructs (transform feedback), shape (n_points, 3)."""
        prog = self.shaders.program("capture.vert", varyings=("out_position",))
        self._idle.use()
        recon.bind(prog)
        out = self.ctx.buffer(reserve=12 * recon.n_points)
        self._shared_vao("capture", prog).transform(out, self.moderngl.POINTS, vertices=recon.n_points)
        data = np.frombuffer(out.read(), dtype="f4").reshape(recon.n_points, 3).astype(np.float64)
        out.release()
        return data

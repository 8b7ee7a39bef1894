"""The renderer: draws a scene of layers into a framebuffer it is given.

It takes ``(ctx, framebuffer)`` and never knows whether the context is
headless or an editor window's. Antialiasing is 4x MSAA in
:class:`Target` (resolved before read-back).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtedit.render.camera import Camera
from rtedit.render.geometry import cylinder, indexed, quad
from rtedit.render.layers import MeshLayer, PointCloudLayer, SkeletonLayer
from rtedit.render.shaders import ShaderLibrary

BACKGROUND = (0.115, 0.125, 0.145)
SPLAT_ABOVE = 20_000  # points; larger clouds are splatted by a compute shader


@dataclass
class Scene:
    """Layers seen through one camera, with an optional ground grid."""

    layers: list
    camera: Camera
    ground: bool = True
    ground_height: float = 0.0
    grid_step: float = 1.0
    background: tuple = BACKGROUND
    shadows: bool = True
    ground_center: tuple | None = None
    extent: float = 10.0


def is_software(ctx) -> bool:
    """Whether the context renders on the CPU (Mesa llvmpipe, softpipe, swrast)."""
    name = ctx.info.get("GL_RENDERER", "").lower()
    return any(n in name for n in ("llvmpipe", "softpipe", "swrast", "software"))


class Target:
    """An offscreen colour + depth target, antialiased, resolved for read-back and display.

    Parameters
    ----------
    antialias : {"auto", "msaa", "fxaa", "none"}
        ``msaa``: 4x multisampling, the best edges (about 2-3x the frame time
        in software rendering); ``fxaa``: one post pass (about 20 ms at
        1280x720 on llvmpipe); ``none``; ``auto`` (default): ``msaa`` on a
        hardware GPU, ``none`` on a software rasteriser, where interaction
        comes first.
    """

    def __init__(self, ctx, size: tuple[int, int], antialias: str = "auto", shaders: ShaderLibrary | None = None):
        if antialias == "auto":
            antialias = "none" if is_software(ctx) else "msaa"
        if antialias not in ("fxaa", "msaa", "none"):
            raise ValueError(f"antialias must be auto, msaa, fxaa or none, not {antialias!r}")
        self.ctx = ctx
        self.size = (int(size[0]), int(size[1]))
        self.antialias = antialias
        self.samples = min(4, ctx.max_samples) if antialias == "msaa" else 0
        self.shaders = shaders or ShaderLibrary(ctx)
        self.texture = ctx.texture(self.size, 4)
        self.texture.filter = (ctx.LINEAR, ctx.LINEAR)
        if self.samples:
            color = ctx.renderbuffer(self.size, 4, samples=self.samples)
        elif antialias == "fxaa":
            color = self._scene_texture = ctx.texture(self.size, 4)
            self._scene_texture.filter = (ctx.LINEAR, ctx.LINEAR)
        else:
            color = self.texture  # no antialiasing: draw straight into the displayed texture
        depth = ctx.depth_renderbuffer(self.size, samples=self.samples)
        self.msaa = ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        self.resolved = self.msaa if antialias == "none" else ctx.framebuffer(color_attachments=[self.texture])
        self._fxaa = None

    def resolve(self) -> None:
        """Make :attr:`texture` hold the antialiased image."""
        if self.antialias == "fxaa":
            if self._fxaa is None:
                prog = self.shaders.program("fullscreen.vert", "fxaa.frag")
                self._fxaa = (prog, self.ctx.vertex_array(prog, []))
            prog, vao = self._fxaa
            self.resolved.use()
            self.ctx.viewport = (0, 0) + self.size
            self._scene_texture.use(0)
            prog["image"].value = 0
            vao.render(vertices=3)
        elif self.antialias == "msaa":
            self.ctx.copy_framebuffer(self.resolved, self.msaa)

    def read(self) -> np.ndarray:
        """RGB image, shape (height, width, 3), uint8, top row first."""
        self.resolve()
        data = np.frombuffer(self.resolved.read(components=3, alignment=1), dtype=np.uint8)
        return data.reshape(self.size[1], self.size[0], 3)[::-1]

    def release(self) -> None:
        if self._fxaa is not None:
            self._fxaa[1].release()
        for obj in {id(o): o for o in (self.msaa, self.resolved, self.texture)}.values():
            obj.release()


class Renderer:
    """Draws :class:`Scene` objects with one shader library per context."""

    def __init__(self, ctx):
        import moderngl
        self.ctx = ctx
        self.moderngl = moderngl
        self.shaders = ShaderLibrary(ctx)
        cyl_p, cyl_n = cylinder(18)
        cyl, cyl_index = indexed(np.concatenate([cyl_p, cyl_n], axis=1))
        self._cylinder = (ctx.buffer(cyl.tobytes()), ctx.buffer(cyl_index.tobytes()))

        self._quad = ctx.buffer(quad().tobytes())
        self._instances: dict = {}
        # A complete framebuffer to bind when nothing is drawn (a standalone context has no
        # default one, and transform feedback still needs a complete framebuffer bound).
        self._idle = ctx.framebuffer(color_attachments=[ctx.renderbuffer((1, 1))])
        self._splat_images: dict = {}
        self._splat_empty = None
        self._splat_vao = None

    def _skeleton_gpu(self, layer: SkeletonLayer) -> dict:
        """Per-layer GPU objects, made once: instance data, a joint-position buffer, vertex arrays."""
        key = id(layer)
        if key not in self._instances:
            bone, joint = layer.instance_data()
            ctx = self.ctx
            bones, joints = ctx.buffer(bone.tobytes()), ctx.buffer(joint.tobytes())
            bone_prog = self.shaders.program("bones.vert", "lit.frag")
            joint_prog = self.shaders.program("joints.vert", "sphere.frag")
            shadow_prog = self.shaders.program("shadow.vert", "shadow.frag")
            self._instances[key] = {
                "layer": layer, "n_bones": len(bone), "n_joints": len(joint), "buffers": (bones, joints),
                "bones": (bone_prog, ctx.vertex_array(
                    bone_prog, [(self._cylinder[0], "3f 3f", "in_position", "in_normal"),
                                (bones, "2i4 2f4 3f4/i", "in_joints", "in_radii", "in_color")],
                    index_buffer=self._cylinder[1], index_element_size=4) if len(bone) else None),
                "joints": (joint_prog, ctx.vertex_array(
                    joint_prog, [(self._quad, "2f", "in_corner"),
                                 (joints, "i4 f4 3f4/i", "in_joint", "in_radius", "in_color")])),
                "shadows": (shadow_prog, ctx.vertex_array(
                    shadow_prog, [(self._quad, "2f", "in_corner"), (joints, "i4 f4 12x/i", "in_joint", "in_radius")])),
            }
        return self._instances[key]

    def splat(self, scene: Scene, viewport) -> None:
        """Run the compute half of large point clouds for ``scene``, before any drawing of the frame."""
        aspect = viewport[2] / max(viewport[3], 1)
        vp = None
        for layer in scene.layers:
            if isinstance(layer, PointCloudLayer) and layer.recon.n_points > SPLAT_ABOVE:
                vp = vp or scene.camera.view_projection(aspect).astype("f4").tobytes()
                self._splat_compute(layer, vp, viewport)

    def idle(self) -> None:
        """Bind the renderer's own 1x1 framebuffer (before releasing a target that is bound)."""
        self._idle.use()

    def forget(self, layer) -> None:
        """Release the GPU objects made for ``layer``."""
        gpu = self._instances.pop(id(layer), None)
        if gpu:
            for name in ("bones", "joints", "shadows"):
                if gpu[name][1] is not None:
                    gpu[name][1].release()
            for buf in gpu["buffers"]:
                buf.release()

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
        if scene.shadows and scene.ground:
            for layer in scene.layers:
                if isinstance(layer, SkeletonLayer):
                    self._shadows(layer, scene, vp)
        for layer in scene.layers:
            if isinstance(layer, SkeletonLayer):
                self._skeleton(layer, vp, eye)
            elif isinstance(layer, PointCloudLayer):
                self._points(layer, vp, scene.camera, viewport)
            elif isinstance(layer, MeshLayer):
                self._mesh(layer, vp, eye)
        ctx.disable(self.moderngl.DEPTH_TEST)

    def _ground(self, scene: Scene, vp: bytes) -> None:
        prog = self.shaders.program("ground.vert", "ground.frag")
        center = scene.ground_center if scene.ground_center is not None else (
            scene.camera.target[0], scene.ground_height, scene.camera.target[2])
        prog["view_projection"].write(vp)
        prog["ground_center"].value = (float(center[0]), float(scene.ground_height), float(center[2]))
        prog["ground_size"].value = float(scene.extent)
        prog["grid_step"].value = float(scene.grid_step)
        prog["ground_color"].value = (0.20, 0.215, 0.24)
        prog["line_color"].value = (0.36, 0.38, 0.42)
        self._blend_over()
        vao = self.ctx.vertex_array(prog, [(self._quad, "2f", "in_corner")])
        vao.render(self.moderngl.TRIANGLES)
        vao.release()
        self.ctx.disable(self.moderngl.BLEND)

    def _blend_over(self) -> None:
        """Blend colour over what is drawn, keeping the image opaque (the editor shows it blended)."""
        mgl = self.moderngl
        self.ctx.enable(mgl.BLEND)
        self.ctx.blend_func = mgl.SRC_ALPHA, mgl.ONE_MINUS_SRC_ALPHA, mgl.ONE, mgl.ONE_MINUS_SRC_ALPHA

    def _shadows(self, layer: SkeletonLayer, scene: Scene, vp: bytes) -> None:
        gpu = self._skeleton_gpu(layer)
        prog, vao = gpu["shadows"]
        layer.recon.bind(prog)
        prog["view_projection"].write(vp)
        prog["ground_height"].value = float(scene.ground_height)
        self._blend_over()
        self.ctx.depth_mask = False
        vao.render(self.moderngl.TRIANGLES, instances=gpu["n_joints"])
        self.ctx.depth_mask = True
        self.ctx.disable(self.moderngl.BLEND)

    def _skeleton(self, layer: SkeletonLayer, vp: bytes, eye) -> None:
        gpu = self._skeleton_gpu(layer)
        for name, count in (("bones", gpu["n_bones"]), ("joints", gpu["n_joints"])):
            prog, vao = gpu[name]
            if vao is None:
                continue
            layer.recon.bind(prog)
            prog["view_projection"].write(vp)
            prog["camera_position"].value = eye
            if "camera_right" in prog:
                prog["camera_right"].value, prog["camera_up"].value = self._billboard_axes
            vao.render(self.moderngl.TRIANGLES, instances=count)

    def _splat_compute(self, layer: PointCloudLayer, vp: bytes, viewport) -> None:
        """Large clouds, first half: splat every point into an image with a compute shader.

        Runs before anything else is drawn in the frame: a dispatch after draws
        makes llvmpipe finish those draws first.
        """
        ctx = self.ctx
        size = (int(viewport[2]), int(viewport[3]))
        images = self._splat_images
        if id(layer) not in images or images[id(layer)].size != size:
            if id(layer) in images:
                images[id(layer)].release()
            images[id(layer)] = ctx.texture(size, 1, dtype="u4")
            images[id(layer)].filter = (ctx.NEAREST, ctx.NEAREST)
        image = images[id(layer)]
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

    def _splat_composite(self, layer: PointCloudLayer, camera: Camera, viewport) -> None:
        """Large clouds, second half: composite the splat image into the scene with depth."""
        ctx = self.ctx
        size = (int(viewport[2]), int(viewport[3]))
        self._splat_images[id(layer)].use(0)
        prog = self.shaders.program("fullscreen.vert", "splat.frag")
        prog["splat"].value = 0
        prog["viewport_origin"].value = (int(viewport[0]), int(viewport[1]))
        # Splat size in pixels at the cloud's distance (the camera's target).
        pixels = layer.size / (2 * np.tan(np.radians(camera.fov) / 2) * camera.distance) * size[1]
        prog["splat_radius"].value = int(np.clip(round(pixels / 2), 0, 1))  # 3-pixel discs at most: each tap costs
        prog["color_low"].value = tuple(float(c) for c in layer.color_low)
        prog["color_high"].value = tuple(float(c) for c in layer.color_high)
        if self._splat_vao is None:
            self._splat_vao = ctx.vertex_array(prog, [])
        self._splat_vao.render(vertices=3)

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
        vao = self.ctx.vertex_array(prog, [])
        vao.render(self.moderngl.POINTS, vertices=layer.recon.n_points)
        vao.release()
        self.ctx.disable(self.moderngl.PROGRAM_POINT_SIZE)

    def _mesh(self, layer: MeshLayer, vp: bytes, eye) -> None:
        prog = self.shaders.program("mesh.vert", "lit.frag")
        layer.recon.bind(prog)
        if not hasattr(layer, "_gpu"):
            layer._gpu = (self.ctx.buffer(layer.rings.astype("i4").tobytes()),
                          self.ctx.buffer(np.asarray(layer.triangles, dtype="i4").tobytes()))
        rings, index = layer._gpu
        rings.bind_to_storage_buffer(2)
        prog["view_projection"].write(vp)
        prog["camera_position"].value = eye
        prog["ring_size"].value = int(layer.ring_size)
        prog["mesh_color"].value = tuple(float(c) for c in layer.color)
        vao = self.ctx.vertex_array(prog, [], index_buffer=index, index_element_size=4)
        vao.render(self.moderngl.TRIANGLES, vertices=int(np.asarray(layer.triangles).size))
        vao.release()

    def capture(self, recon) -> np.ndarray:
        """Read back what the GPU reconstructs (transform feedback), shape (n_points, 3)."""
        prog = self.shaders.program("capture.vert", varyings=("out_position",))
        self._idle.use()
        recon.bind(prog)
        out = self.ctx.buffer(reserve=12 * recon.n_points)
        vao = self.ctx.vertex_array(prog, [])
        vao.transform(out, self.moderngl.POINTS, vertices=recon.n_points)
        data = np.frombuffer(out.read(), dtype="f4").reshape(recon.n_points, 3).astype(np.float64)
        vao.release()
        out.release()
        return data

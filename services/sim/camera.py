"""Stationary cameras: rendered every `k` physics steps (k = 1 / (rate_hz * dt)),
JPEG-encoded, with intrinsics and extrinsics.

Rendering reads the physics state as of the step it is called after; it never changes
it (NOTES.md: poses are bit-identical with or without rendering).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import cv2
import numpy as np
import sapien  # type: ignore[import-untyped]  # ships no type information

from schemas.camera import CameraInfo
from services.sim.geometry import look_at, optical_pose, to_wire
from services.sim.truth import frame_period_steps
from services.sim.world import SimWorld
from services.world.scene import Camera

JPEG_QUALITY = 90


@dataclass(frozen=True)
class Frame:
    camera: str
    step: int
    stamp_ns: int
    jpeg: bytes
    info: CameraInfo
    render_s: float  # wall time of rendering and encoding (for benchmarks only)


class CameraRig:
    """The scene's cameras (or the named ones) in a built world."""

    def __init__(self, world: SimWorld, names: list[str] | None = None) -> None:
        self.world = world
        specs = world.scene.spec.cameras
        unknown = sorted(set(names or []) - {c.name for c in specs})
        if unknown:
            raise ValueError(f"the scene has no camera {', '.join(unknown)}")
        self.specs = [c for c in specs if names is None or c.name in names]
        self.cameras: list[tuple[Camera, sapien.render.RenderCameraComponent, CameraInfo, int]] = []
        for spec in self.specs:
            camera = world.sapien_scene.add_camera(
                spec.name, spec.width_px, spec.height_px, 1.0, spec.near_m, spec.far_m
            )
            camera.set_focal_lengths(spec.fx_px, spec.fy_px)
            camera.set_principal_point(spec.cx_px, spec.cy_px)
            pose = look_at(spec.position_m, spec.look_at_m)
            camera.set_entity_pose(pose)
            every = frame_period_steps(spec.rate_hz, world.dt_s)
            self.cameras.append((spec, camera, _info(spec, pose), every))

    def due(self, step: int) -> bool:
        return any(step % every == 0 for *_, every in self.cameras)

    def render_now(self) -> list[Frame]:
        """Frames of every camera now, due or not (to warm the renderer up)."""
        return self._render(self.cameras)

    def render(self) -> list[Frame]:
        """Frames of the cameras due at the world's current step."""
        step = self.world.step
        return self._render([c for c in self.cameras if step % c[3] == 0])

    def _render(
        self, due: list[tuple[Camera, sapien.render.RenderCameraComponent, CameraInfo, int]]
    ) -> list[Frame]:
        step = self.world.step
        if not due:
            return []
        self.world.sapien_scene.update_render()
        frames = []
        for spec, camera, info, _ in due:
            start = time.perf_counter()
            camera.take_picture()
            rgba = camera.get_picture("Color")
            rgb = (np.clip(rgba[..., :3], 0.0, 1.0) * 255).astype(np.uint8)
            ok, jpeg = cv2.imencode(
                ".jpg",
                cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR),
                [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY],
            )
            assert ok
            frames.append(
                Frame(
                    camera=spec.name,
                    step=step,
                    stamp_ns=self.world.stamp_ns,
                    jpeg=jpeg.tobytes(),
                    info=info,
                    render_s=time.perf_counter() - start,
                )
            )
        return frames


def _info(spec: Camera, pose: sapien.Pose) -> CameraInfo:
    k = (spec.fx_px, 0.0, spec.cx_px, 0.0, spec.fy_px, spec.cy_px, 0.0, 0.0, 1.0)
    return CameraInfo(
        frame_id=f"camera/{spec.name}",
        width=spec.width_px,
        height=spec.height_px,
        k=k,
        world_from_camera=to_wire(optical_pose(pose)),
    )

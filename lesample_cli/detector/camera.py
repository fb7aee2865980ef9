"""The robot's head camera in pybullet: RGB, metric depth, instance masks, intrinsics, pose.

Conventions: the camera frame is OpenCV's (x right, y down, z forward); ``K`` is the 3x3
pinhole matrix and ``T_world_cam`` the 4x4 camera-to-world transform. Depth is the metric z
along the optical axis, recovered from pybullet's non-linear depth buffer. Instance masks hold
0 for the background and k > 0 for the k-th instance name; the names are the scene's item ids,
which are arbitrary labels and carry no class.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from lesample.sim import layout

NEAR, FAR = 0.05, 5.0


@dataclass(frozen=True)
class CameraPose:
    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    fov: float  # vertical field of view, degrees
    size: tuple[int, int]  # width, height
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)


def head_camera(size: tuple[int, int] | None = None, stance: Any = None) -> CameraPose:
    """The head camera as the robot stands at the home stance, or at ``stance`` (anything
    with ``x``, ``y`` and ``yaw``: the pelvis on the floor, sim/stance.py): the camera is on
    the torso, so it turns and moves with the robot."""
    eye, target = layout.HEAD_CAMERA_EYE, layout.HEAD_CAMERA_TARGET
    if stance is not None:
        eye, target = _carried(eye, stance), _carried(target, stance)
    return CameraPose(tuple(eye), tuple(target), float(layout.HEAD_CAMERA_FOV),
                      tuple(size or layout.IMAGE_SIZE))


def _carried(point, stance) -> tuple[float, float, float]:
    """``point``, given as seen from the home stance (the world origin, facing +x), as seen
    from ``stance``."""
    c, s = math.cos(stance.yaw), math.sin(stance.yaw)
    x, y, z = point
    return (float(stance.x + c * x - s * y), float(stance.y + s * x + c * y), float(z))


def intrinsics(cam: CameraPose) -> np.ndarray:
    width, height = cam.size
    f = (height / 2) / math.tan(math.radians(cam.fov) / 2)
    return np.array([[f, 0, width / 2], [0, f, height / 2], [0, 0, 1]], dtype=float)


def cam_to_world(cam: CameraPose) -> np.ndarray:
    eye, target, up = (np.asarray(v, dtype=float) for v in (cam.eye, cam.target, cam.up))
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2], pose[:3, 3] = x, y, z, eye
    return pose


@dataclass
class Frame:
    """One RGB-D image with instance masks (what an RGB-D camera and a class-agnostic
    instance segmenter give)."""

    rgb: np.ndarray  # (H, W, 3) uint8
    depth: np.ndarray  # (H, W) float32, metres
    instances: np.ndarray  # (H, W) int32, 0 background, k -> names[k - 1]
    names: tuple[str, ...]
    K: np.ndarray
    T_world_cam: np.ndarray
    measured: bool = True  # depth was measured (else: each instance at its contact depth)

    def mask(self, k: int) -> np.ndarray:
        return self.instances == k

    def pixels(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Rows and columns of instance ``k``'s pixels (one sort of the mask, then cached)."""
        if getattr(self, "_starts", None) is None:
            flat = self.instances.ravel()
            self._order = np.argsort(flat, kind="stable")
            counts = np.bincount(flat, minlength=len(self.names) + 1)
            self._starts = np.concatenate([[0], np.cumsum(counts)])
        idx = self._order[self._starts[k]:self._starts[k + 1]]
        return np.divmod(idx, self.instances.shape[1])


def render(client: int, bodies: dict[str, int], cam: CameraPose,
           light: dict | None = None) -> Frame:
    """Render ``cam`` with pybullet's TinyRenderer; ``bodies`` maps instance names to body ids.
    ``light`` holds getCameraImage's light keywords (lightDirection, lightColor, ...)."""
    import pybullet as p

    width, height = cam.size
    view = p.computeViewMatrix(cam.eye, cam.target, cam.up)
    proj = p.computeProjectionMatrixFOV(cam.fov, width / height, NEAR, FAR)
    extra = dict(light or {})
    _, _, rgba, zbuf, seg = p.getCameraImage(
        width, height, view, proj, renderer=p.ER_TINY_RENDERER, shadow=0,
        physicsClientId=client, **extra)
    rgba = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)
    zbuf = np.asarray(zbuf, dtype=np.float32).reshape(height, width)
    seg = np.asarray(seg, dtype=np.int64).reshape(height, width)
    depth = (FAR * NEAR / (FAR - (FAR - NEAR) * zbuf)).astype(np.float32)
    names = tuple(sorted(bodies))
    instances = np.zeros((height, width), dtype=np.int32)
    for k, name in enumerate(names, 1):
        instances[seg == bodies[name]] = k
    return Frame(rgba[..., :3].copy(), depth, instances, names, intrinsics(cam), cam_to_world(cam))


def world_points(frame: Frame, pixels) -> np.ndarray:
    """The (N, 3) world points of ``pixels`` (a boolean mask, or rows and columns), each
    pixel's centre back-projected through the depth."""
    v, u = np.nonzero(pixels) if isinstance(pixels, np.ndarray) else pixels
    z = frame.depth[v, u].astype(float)
    K = frame.K
    x = (u + 0.5 - K[0, 2]) * z / K[0, 0]
    y = (v + 0.5 - K[1, 2]) * z / K[1, 1]
    cam = np.stack([x, y, z, np.ones_like(z)], axis=1)
    return (cam @ frame.T_world_cam.T)[:, :3]

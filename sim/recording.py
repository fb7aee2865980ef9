"""Watching an episode without a display: frames from a fixed camera rendered by pybullet's
software renderer into an .mp4 (imageio-ffmpeg) or a .gif, and a PNG of the packed tote."""

from __future__ import annotations

import math
import os

import imageio.v2 as imageio
import numpy as np
from lesample.sim.quiet import import_pybullet

p = import_pybullet()  # noqa: E305 (without its banner on stderr)

from lesample.errors import FileError
from lesample.fileio import write_bytes
from lesample.sim import layout

FPS = 10  # frames per simulated second
SIZE = (480, 360)  # width, height
# A view from the front left, above the table, taking in the robot, the table and the tote.
EYE, TARGET = (1.35, 0.85, 1.75), (0.30, 0.0, 0.95)
SNAPSHOT_EYE_HEIGHT = 0.9  # m above the table top, looking straight down into the tote
SNAPSHOT_FOV = 45.0  # degrees
SNAPSHOT_MARGIN = 0.04  # m of table seen beyond the tote's rim, at least


def render(client: int, eye, target, size=SIZE, up=(0, 0, 1), fov: float = 50.0) -> np.ndarray:
    view = p.computeViewMatrix(eye, target, up, physicsClientId=client)
    proj = p.computeProjectionMatrixFOV(fov, size[0] / size[1], 0.05, 5.0,
                                        physicsClientId=client)
    _, _, rgba, _, _ = p.getCameraImage(size[0], size[1], view, proj,
                                        renderer=p.ER_TINY_RENDERER, physicsClientId=client)
    return np.reshape(np.asarray(rgba, dtype=np.uint8), (size[1], size[0], 4))[:, :, :3]


def _check_path(path: str, suffixes: tuple[str, ...]) -> str:
    if not path.lower().endswith(suffixes):
        raise FileError(f"expected a {' or '.join(suffixes)} file", source=path)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise FileError("its folder does not exist", source=path)
    return path


class Recorder:
    """Renders a frame every 1/FPS simulated seconds; ``tick`` is called every physics step."""

    def __init__(self, client: int, path: str, dt: float):
        self.client, self.path = client, _check_path(path, (".mp4", ".gif"))
        self.every = max(1, int(round(1.0 / (FPS * dt))))
        self.steps = 0
        self.frames = 0
        self.overlay = ""  # a line drawn on every frame (lesample replay: step, action, mistakes)
        if path.lower().endswith(".gif"):
            self.writer = imageio.get_writer(path, mode="I", duration=1000 / FPS, loop=0)
        else:
            self.writer = imageio.get_writer(path, fps=FPS, macro_block_size=8)

    def frame(self) -> np.ndarray:
        image = render(self.client, EYE, TARGET)
        return with_text(image, self.overlay) if self.overlay else image

    def tick(self) -> None:
        if self.steps % self.every == 0:
            self.writer.append_data(self.frame())
            self.frames += 1
        self.steps += 1

    def close(self) -> None:
        if self.writer is not None:
            if self.frames == 0:
                self.writer.append_data(self.frame())
            self.writer.close()
            self.writer = None


def with_text(image: np.ndarray, text: str) -> np.ndarray:
    """``image`` with ``text`` on a dark band along its top."""
    from PIL import Image, ImageDraw

    canvas = Image.fromarray(image)
    draw = ImageDraw.Draw(canvas)
    draw.rectangle((0, 0, canvas.width, 18), fill=(20, 20, 20))
    draw.text((6, 3), text, fill=(255, 255, 255))
    return np.asarray(canvas)


def write_snapshot(client: int, path: str, box_xy, box_slots: int = 4) -> None:
    """The tote for ``box_slots`` seen from straight above, its rim inside the image with
    SNAPSHOT_MARGIN to spare (the 3 x 3 tote needs a higher eye than the demo tote)."""
    _check_path(path, (".png",))
    x, y, z = layout.table_to_world(tuple(box_xy))
    outer = layout.tote(box_slots).outer
    half_view = math.tan(math.radians(SNAPSHOT_FOV) / 2)
    over_rim = (max(outer[:2]) / 2 + SNAPSHOT_MARGIN) / half_view
    eye = max(SNAPSHOT_EYE_HEIGHT, outer[2] + over_rim)
    image = render(client, (x, y, z + eye), (x, y, z), size=(480, 480),
                   up=(1, 0, 0), fov=SNAPSHOT_FOV)
    write_bytes(path, imageio.imwrite("<bytes>", image, format="png"))  # lesample's one writer

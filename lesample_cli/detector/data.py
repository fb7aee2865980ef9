"""The project's own training and test set: random grocery clutter rendered in pybullet.

Each scene is drawn from its own seed (``scene_seed(split, index, seed)``): 3 to 9 items of
random classes on the table, stacked on one another, in the tote or lying on a side, at random
yaw; the head camera jittered in position, aim and field of view; random light direction,
colour and shading; the table and the tote recoloured. Every visible instance becomes one
labelled crop. The splits draw from disjoint seed streams, so test scenes are never seen in
training.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.detector import camera
from lesample.detector.crops import N_FEATURES, CROP, crops
from lesample.sim import layout

SPLITS = {"train": 1, "val": 2, "test": 3}
COPIES = 3  # bodies per class in the pool, so a scene may hold three items of a class
PARK = (0.0, 5.0, 0.0)
ITEMS = (3, 13)  # items per training scene: at least, and fewer than
DISTRACTORS = 4  # non-grocery bodies in the pool (background for the segmenter)
COLOUR_JITTER = 0.04  # per channel, on each item's body and label colours
ROBOT_SHOWN = 0.6  # share of the scenes with the robot in view


def scene_seed(split: str, index: int, seed: int) -> np.random.SeedSequence:
    return np.random.SeedSequence([seed, SPLITS[split], index])


@dataclass
class Dataset:
    patches: np.ndarray  # (N, CROP, CROP, 4) uint8
    features: np.ndarray  # (N, N_FEATURES) float32
    labels: np.ndarray  # (N,) int64, index into the catalogue's class order
    pixels: np.ndarray  # (N,) visible pixels of each instance

    @staticmethod
    def empty() -> "Dataset":
        return Dataset(np.zeros((0, CROP, CROP, 4), np.uint8), np.zeros((0, N_FEATURES), np.float32),
                       np.zeros(0, np.int64), np.zeros(0, np.int64))


class ClutterStage:
    """A pybullet client with the fixtures and a pool of item bodies, re-arranged per scene."""

    def __init__(self, catalogue: Catalogue | None = None):
        import pybullet as p
        from lesample.sim.bodies import create_item
        from lesample.sim.static_world import build_fixtures

        self.p = p
        self.catalogue = catalogue or default_catalogue()
        self.client = p.connect(p.DIRECT)
        self.fixtures = build_fixtures(self.client)
        self.pool = [(c, create_item(self.client, self.catalogue[c], PARK))
                     for c in self.catalogue.names for _ in range(COPIES)]
        self.distractors = [self._distractor(k) for k in range(DISTRACTORS)]
        self._robot()

    def _robot(self) -> None:
        """The robot itself, seen at the bottom of the head camera's view in the physical
        world; its arms may reach over the table (partial occlusion)."""
        from lesample.sim import digit

        self.digit = digit.build_digit(self.client)
        self.robot_home = [(b, *self.p.getBasePositionAndOrientation(b, physicsClientId=self.client))
                           for b in self.digit.bodies]

    def _pose_robot(self, rng: np.random.Generator) -> None:
        from lesample.sim import digit

        shown = rng.random() < ROBOT_SHOWN
        for body, pos, orn in self.robot_home:
            where = pos if shown else np.add(pos, PARK)
            self.p.resetBasePositionAndOrientation(body, list(where), orn,
                                                   physicsClientId=self.client)
        if shown:
            for arm in self.digit.arms.values():
                q = np.clip(arm.home() + rng.normal(0, 0.35, 4), -digit.LIMITS, digit.LIMITS)
                digit.set_joints(self.client, arm, q)

    def _distractor(self, k: int) -> int:
        """A thing on the table that is no grocery item: a box or a cylinder of its own size."""
        from lesample.sim.bodies import create_box_body

        p, c = self.p, self.client
        if k % 2:
            vis = p.createVisualShape(p.GEOM_CYLINDER, radius=0.02 + 0.01 * k, length=0.05 + 0.03 * k,
                                      physicsClientId=c)
            return p.createMultiBody(0, -1, vis, PARK, physicsClientId=c)
        return create_box_body(c, (0.03 + 0.01 * k, 0.02 + 0.008 * k, 0.015 + 0.015 * k), PARK,
                               (0.5, 0.5, 0.5, 1.0))

    def close(self) -> None:
        self.p.disconnect(self.client)

    def _recolour(self, rng: np.random.Generator) -> None:
        table = np.clip(np.array([0.55, 0.42, 0.30]) + rng.normal(0, 0.08, 3), 0, 1)
        tote = np.clip(np.array([0.20, 0.45, 0.30]) + rng.normal(0, 0.08, 3), 0, 1)
        for k, body in enumerate(self.fixtures):
            rgb = table if k == 0 else tote
            self.p.changeVisualShape(body, -1, rgbaColor=[*rgb, 1.0], physicsClientId=self.client)

    def _recolour_item(self, rng: np.random.Generator, cls: str, body: int) -> None:
        """Print varies: each item's body and label colours jittered a little."""
        item = self.catalogue[cls]
        colours = [item.rgba] + ([item.label_rgba] if item.label_rgba is not None else [])
        for k, rgba in enumerate(colours):
            rgb = np.clip(np.array(rgba[:3]) * rng.uniform(0.9, 1.1)
                          + rng.normal(0, COLOUR_JITTER, 3), 0, 1)
            self.p.changeVisualShape(body, -1, shapeIndex=k, rgbaColor=[*rgb, 1.0],
                                     physicsClientId=self.client)

    def arrange(self, rng: np.random.Generator, items: tuple[int, int] = ITEMS) -> dict[str, int]:
        """Draw a scene; returns instance name -> body id of the items in it."""
        self._recolour(rng)
        for body in [b for _, b in self.pool] + self.distractors:
            self.p.resetBasePositionAndOrientation(body, PARK, (0, 0, 0, 1),
                                                   physicsClientId=self.client)
        chosen = rng.choice(len(self.pool), size=int(rng.integers(*items)), replace=False)
        placed: list[tuple] = []  # per stack: x, y, top z, footprint radius, yaw, top item
        bodies = {}
        self.support: dict[str, str] = {}  # the truth: each item's support (for evaluation)
        for n, k in enumerate(chosen):
            cls, body = self.pool[k]
            self._recolour_item(rng, cls, body)
            if self._place(rng, self.catalogue[cls], body, placed, f"i{n}"):
                bodies[f"i{n}"] = body
        self._scatter_distractors(rng, placed)
        self._pose_robot(rng)
        return bodies

    def _scatter_distractors(self, rng: np.random.Generator, placed: list[tuple]) -> None:
        """Half of the scenes get one to three distractors among the items, on the table."""
        if rng.random() < 0.5:
            return
        for k in rng.choice(DISTRACTORS, size=int(rng.integers(1, 4)), replace=False):
            body = self.distractors[k]
            xy = self._free_spot(rng, 0.05, placed, in_box=False)
            if xy is None:
                continue
            rgb = rng.uniform(0.05, 0.95, 3)
            self.p.changeVisualShape(body, -1, rgbaColor=[*rgb, 1.0], physicsClientId=self.client)
            lo, hi = self.p.getAABB(body, physicsClientId=self.client)
            z = layout.TABLE_TOP_Z + (hi[2] - lo[2]) / 2
            quat = self.p.getQuaternionFromEuler((0, 0, float(rng.uniform(-math.pi, math.pi))))
            self.p.resetBasePositionAndOrientation(body, (*xy, z), quat, physicsClientId=self.client)
            placed.append((*xy, layout.TABLE_TOP_Z + hi[2] - lo[2], 0.05, 0.0, None))

    def _place(self, rng, item, body, placed, name: str) -> bool:
        """Put ``item`` on a free spot of the table or the tote floor, or on top of a stack
        (then half of the time squared up with the item below, as scenes stack them)."""
        roll, yaw, height, radius = self._pose(rng, item)
        mode = rng.random()
        if mode < 0.3 and placed:
            k = int(rng.integers(len(placed)))
            x0, y0, base, r0, yaw0, below = placed[k]
            x, y = x0 + rng.normal(0, 0.015), y0 + rng.normal(0, 0.015)
            yaw = yaw0 if rng.random() < 0.5 else yaw
            placed[k] = (x, y, base + height, max(radius, r0), yaw, name)
            self.support[name] = below
        else:
            in_box = mode > 0.82
            xy = self._free_spot(rng, radius, placed, in_box)
            if xy is None:
                return False
            (x, y), base = xy, layout.TABLE_TOP_Z + (layout.BOX_WALL if in_box else 0.0)
            placed.append((x, y, base + height, radius, yaw, name))
            self.support[name] = "box" if in_box else "table"
        quat = self.p.getQuaternionFromEuler((roll, 0.0, yaw))
        self.p.resetBasePositionAndOrientation(body, (x, y, base + height / 2), quat,
                                               physicsClientId=self.client)
        return True

    @staticmethod
    def _pose(rng, item):
        """A resting pose: mostly largest face down, sometimes on a side; any yaw. Returns
        roll, yaw, height and the radius of the footprint's circle."""
        sx, sy, sz = item.size
        roll, height, extent = 0.0, sz, (sx, sy)
        if rng.random() < 0.15:
            roll, height, extent = math.pi / 2, sy, (sx, sz)
        yaw = float(rng.uniform(-math.pi, math.pi))
        return roll, yaw, height, 0.45 * math.hypot(*extent)

    def _free_spot(self, rng, radius, placed, in_box: bool):
        cx, cy, _ = layout.table_to_world(layout.BOX_CENTER)
        ix, iy = (layout.BOX_OUTER[0] / 2 - 0.03, layout.BOX_OUTER[1] / 2 - 0.03)
        for _ in range(30):
            if in_box:
                x, y = cx + rng.uniform(-ix, ix) * 0.7, cy + rng.uniform(-iy, iy) * 0.7
            else:
                hx, hy = layout.TABLE_SIZE[0] / 2 - 0.03, layout.TABLE_SIZE[1] / 2 - 0.04
                x, y = layout.table_to_world((rng.uniform(-hx, hx), rng.uniform(-hy, hy)))[:2]
                if abs(x - cx) < layout.BOX_OUTER[0] / 2 + radius and \
                        abs(y - cy) < layout.BOX_OUTER[1] / 2 + radius:
                    continue
            if all(math.hypot(x - px, y - py) > radius + pr for px, py, _, pr, *_ in placed):
                return x, y
        return None


def jittered_camera(rng: np.random.Generator) -> camera.CameraPose:
    cam = camera.head_camera()
    eye = np.array(cam.eye) + rng.normal(0, [0.06, 0.08, 0.06])
    target = np.array(cam.target) + rng.normal(0, [0.08, 0.12, 0.03])
    return camera.CameraPose(tuple(eye), tuple(target), cam.fov + float(rng.normal(0, 4)), cam.size)


def random_light(rng: np.random.Generator) -> dict:
    direction = rng.normal(0, 1, 3)
    direction[2] = abs(direction[2]) + 0.5
    return {"lightDirection": list(direction), "lightColor": list(rng.uniform(0.8, 1.0, 3)),
            "lightAmbientCoeff": float(rng.uniform(0.4, 0.8)),
            "lightDiffuseCoeff": float(rng.uniform(0.3, 0.7)),
            "lightSpecularCoeff": float(rng.uniform(0.0, 0.3))}


def render_split(split: str, n_scenes: int, seed: int, stage: ClutterStage | None = None,
                 start: int = 0) -> Dataset:
    """Crops of every visible item in scenes ``start .. start + n_scenes - 1`` of ``split``."""
    own = stage is None
    stage = stage or ClutterStage()
    names = stage.catalogue.names
    label_of = {body: names.index(cls) for cls, body in stage.pool}
    out: list[tuple] = []
    try:
        for index in range(start, start + n_scenes):
            rng = np.random.default_rng(scene_seed(split, index, seed))
            bodies = stage.arrange(rng)
            frame = camera.render(stage.client, bodies, jittered_camera(rng), random_light(rng))
            out += [(c.patch, c.features, label_of[bodies[c.name]], c.pixels) for c in crops(frame)]
    finally:
        if own:
            stage.close()
    if not out:
        return Dataset.empty()
    patches, feats, labels, pixels = zip(*out)
    return Dataset(np.stack(patches), np.stack(feats), np.array(labels, np.int64),
                   np.array(pixels, np.int64))

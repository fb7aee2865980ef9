"""Where the robot stands: stance poses along the table's near and far sides, and the time a
planar base move between two of them takes.

Digit walks (the paper's robot stands still; ours must reach a real table): a stance is a
pelvis position on the floor and a heading, STANDOFF behind a table edge, facing the table.
Stances lie every STEP along both long sides; a move to the far side goes round the nearer
end of the table. The legs' steps are not simulated (FACTS.md: fixed legs): the base is put
at the new stance and the move costs its walking time in robot time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lesample.sim import digit, layout

STANDOFF = layout.TABLE_NEAR  # m from a table edge to the pelvis: the home stance's 0.12 m
STEP = 0.20  # m between stances along a side
WALK_SPEED = 0.5  # m/s: a careful indoor pace (ours; Digit walks faster)
TURN_SPEED = 1.0  # rad/s turning on the spot (ours)
SETTLE = 0.5  # s to come to a standstill after a move (ours)
AROUND = 0.35  # m: the path round a table end keeps this far beyond it
APPROACH_CONE = math.radians(50)  # the widest forearm tilt from vertical the arms accept (no wrist)
SWIVELS = np.linspace(-math.pi, math.pi, 24, endpoint=False)


@dataclass(frozen=True)
class Stance:
    x: float
    y: float
    yaw: float  # 0: at the near side, facing +x; pi: at the far side, facing -x

    @property
    def far(self) -> bool:
        return abs(self.yaw) > 1.0


HOME = Stance(0.0, 0.0, 0.0)


def stances(table: layout.Table) -> list[Stance]:
    """Every stance along both long sides of ``table``, the home stance first."""
    half = table.size[1] / 2
    n = int(half // STEP)
    ys = [table.center[1] + k * STEP for k in range(-n, n + 1)]
    far_x = table.center[0] + table.size[0] / 2 + STANDOFF
    near = [Stance(0.0, round(y, 4), 0.0) for y in ys]
    far = [Stance(round(far_x, 4), round(y, 4), math.pi) for y in ys]
    return sorted(near + far, key=lambda s: s != HOME)


def walk_length(a: Stance, b: Stance, table: layout.Table) -> float:
    """Metres walked from ``a`` to ``b``: along the side, or round the nearer table end."""
    if a.far == b.far:
        return math.hypot(a.x - b.x, a.y - b.y)
    end = table.size[1] / 2 + AROUND
    across = abs(a.x - b.x)
    return min(abs(a.y - e) + abs(b.y - e) for e in (table.center[1] - end, table.center[1] + end)
               ) + across


def walk_time(a: Stance, b: Stance, table: layout.Table) -> float:
    """Robot seconds of the base move from ``a`` to ``b`` (zero when they are the same)."""
    if a == b:
        return 0.0
    turn = abs((b.yaw - a.yaw + math.pi) % (2 * math.pi) - math.pi)
    return walk_length(a, b, table) / WALK_SPEED + turn / TURN_SPEED + SETTLE


def arms_at(where: Stance) -> list[digit.Arm]:
    """Both arms as they stand at ``where`` (shoulders placed, no pybullet bodies)."""
    c, s = math.cos(where.yaw), math.sin(where.yaw)
    out = []
    for side, sign in (("left", 1.0), ("right", -1.0)):
        lx, ly = digit.SHOULDER[0], sign * digit.SHOULDER[1]
        shoulder = np.array([where.x + c * lx - s * ly, where.y + s * lx + c * ly,
                             layout.PELVIS_HEIGHT + digit.SHOULDER[2]])
        out.append(digit.Arm(side, -1, shoulder, where.yaw))
    return out


def reaches(where: Stance, point) -> bool:
    """Whether an arm at ``where`` puts its cup on ``point`` from above, within the
    approach cone and the joint limits (kinematics only: no collision check)."""
    for arm in arms_at(where):
        for d in digit.approach_directions(arm, point, SWIVELS):
            if math.acos(max(-1.0, min(1.0, -d[2]))) <= APPROACH_CONE and \
                    digit.ik_solutions(arm, point, d):
                return True
    return False

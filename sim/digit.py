"""A Digit-like robot for packing: a standing torso with fixed legs and two 4-joint arms that
end in suction cups, built in code from primitives (no URDF file to keep in sync).

Numbers from shared/reference/FACTS.md (Agility Robotics Digit v3, public descriptions):
the arm joints in order shoulder roll, shoulder pitch, shoulder yaw, elbow, with limits
+-1.309, +-2.5307, +-1.7453, +-1.3526 rad and speed limits 4.58, 4.58, 7.33, 4.58 rad/s;
upper arm 0.376 m, forearm 0.354 m; shoulder roll joint at (-0.001, +-0.12, 0.40) m from the
pelvis, which stands 1.00 m above the floor; torso top about 1.52 m.

Simplifications (said here so nobody mistakes them for Digit's): the three shoulder axes meet
in one point (a spherical shoulder), which makes the inverse kinematics closed-form; each arm
is its own pybullet body with a fixed base at the shoulder, so arm-torso and arm-arm contacts
are ordinary body-body contacts; the legs are fixed. Digit has no wrist: the suction cup sits
on a passive gimbal that keeps the held item level, with a small yaw stage (our addition) so a
box can be turned to fit a slot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from lesample.sim.quiet import import_pybullet

p = import_pybullet()  # noqa: E305 (without its banner on stderr)

from lesample.sim import layout

JOINTS = ("shoulder_roll", "shoulder_pitch", "shoulder_yaw", "elbow")
LIMITS = np.array([1.309, 2.5307, 1.7453, 1.3526])  # rad, +- (FACTS.md)
SPEEDS = np.array([4.58, 4.58, 7.33, 4.58])  # rad/s (FACTS.md)
UPPER_ARM = 0.376  # pitch joint to elbow, m (FACTS.md)
FOREARM = 0.354  # elbow to hand, m (FACTS.md)
CUP_LENGTH = 0.04  # suction cup below the hand (ours)
# FACTS.md gives the elbow's range, not where its zero is. We mount the forearm bent by this
# much at zero (our choice; Digit's arms rest bent), so the bend spans -0.35 .. 2.35 rad.
ELBOW_ZERO = 1.0
REACH = FOREARM + CUP_LENGTH  # elbow to the cup's contact point
SHOULDER = (-0.001, 0.12, 0.40)  # from the pelvis (FACTS.md); y is +- per side
TORSO_TOP = 1.52  # m above the floor (FACTS.md)
ARM_RADIUS, FOREARM_RADIUS, CUP_RADIUS = 0.035, 0.03, 0.02
CUP_LINK = 4
# Joint values with both arms out of the way: the upper arm swung back and out, the elbow bent.
HOME = np.array([0.35, 0.55, 0.0, -1.2])
GREY, DARK = (0.55, 0.57, 0.6, 1.0), (0.2, 0.22, 0.25, 1.0)


@dataclass
class Arm:
    side: str  # "left" (+y) or "right" (-y) of the robot
    body: int
    shoulder: np.ndarray  # world position of the spherical shoulder
    yaw: float = 0.0  # the robot's heading (its stance, sim/stance.py): 0 faces +x

    @property
    def frame(self) -> np.ndarray:
        """Rotation from the robot's frame to the world's."""
        return _rz(self.yaw)

    @property
    def sign(self) -> float:
        return 1.0 if self.side == "left" else -1.0

    def home(self) -> np.ndarray:
        return HOME * np.array([self.sign, 1.0, self.sign, 1.0])


@dataclass
class Digit:
    client: int
    torso: int
    arms: dict[str, Arm]
    base: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y, yaw of the pelvis on the floor

    @property
    def bodies(self) -> tuple[int, ...]:
        return (self.torso,) + tuple(a.body for a in self.arms.values())

    def move_base(self, x: float, y: float, yaw: float) -> None:
        """Stand at (x, y) facing ``yaw``: the torso and both arms' bases go there (the
        joints keep their values). The legs' steps are not simulated (FACTS.md: fixed legs)."""
        self.base = (float(x), float(y), float(yaw))
        orn = p.getQuaternionFromEuler((0, 0, yaw))
        p.resetBasePositionAndOrientation(self.torso, [x, y, layout.PELVIS_HEIGHT], orn,
                                          physicsClientId=self.client)
        for arm in self.arms.values():
            arm.yaw = float(yaw)
            arm.shoulder = np.array([x, y, 0.0]) + _rz(yaw) @ _shoulder_local(arm.side)
            p.resetBasePositionAndOrientation(arm.body, arm.shoulder.tolist(), orn,
                                              physicsClientId=self.client)


def _shoulder_local(side: str) -> np.ndarray:
    x, y, z = SHOULDER
    return np.array([x, (1.0 if side == "left" else -1.0) * y, layout.PELVIS_HEIGHT + z])


def _capsule(client: int, radius: float, length: float, rgba, below: float):
    """Collision and visual capsules along -z, centred ``below`` the link frame."""
    frame = [0, 0, -below]
    col = p.createCollisionShape(p.GEOM_CAPSULE, radius=radius, height=length,
                                 collisionFramePosition=frame, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_CAPSULE, radius=radius, length=length,
                              visualFramePosition=frame, rgbaColor=rgba, physicsClientId=client)
    return col, vis


def _cup(client: int):
    frame = [0, 0, -CUP_LENGTH / 2]
    col = p.createCollisionShape(p.GEOM_CYLINDER, radius=CUP_RADIUS, height=CUP_LENGTH,
                                 collisionFramePosition=frame, physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_CYLINDER, radius=CUP_RADIUS, length=CUP_LENGTH,
                              visualFramePosition=frame, rgbaColor=DARK, physicsClientId=client)
    return col, vis


def _arm(client: int, side: str) -> Arm:
    shoulder = _shoulder_local(side)
    upper = _capsule(client, ARM_RADIUS, UPPER_ARM - 2 * ARM_RADIUS, GREY, UPPER_ARM / 2)
    fore = _capsule(client, FOREARM_RADIUS, FOREARM - 2 * FOREARM_RADIUS, GREY, FOREARM / 2)
    shapes = [(-1, -1), (-1, -1), upper, fore, _cup(client)]
    # roll (x), pitch (y), yaw (z, along the upper arm), elbow (y), then the fixed cup.
    offsets = [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, -UPPER_ARM], [0, 0, -FOREARM]]
    axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1]]
    kinds = [p.JOINT_REVOLUTE] * 4 + [p.JOINT_FIXED]
    orientations = [[0, 0, 0, 1]] * 5
    orientations[3] = p.getQuaternionFromEuler([0, ELBOW_ZERO, 0])
    body = p.createMultiBody(
        baseMass=0, basePosition=shoulder.tolist(),
        linkMasses=[0.3, 0.3, 1.2, 0.8, 0.1],
        linkCollisionShapeIndices=[s[0] for s in shapes],
        linkVisualShapeIndices=[s[1] for s in shapes],
        linkPositions=offsets, linkOrientations=orientations,
        linkInertialFramePositions=[[0, 0, 0]] * 5,
        linkInertialFrameOrientations=[[0, 0, 0, 1]] * 5,
        linkParentIndices=[0, 1, 2, 3, 4], linkJointTypes=kinds, linkJointAxis=axes,
        physicsClientId=client)
    for j in range(4):
        p.changeDynamics(body, j, jointLowerLimit=-LIMITS[j], jointUpperLimit=LIMITS[j],
                         physicsClientId=client)
    arm = Arm(side, body, shoulder)
    set_joints(client, arm, arm.home())
    return arm


def _torso(client: int) -> int:
    """Pelvis, torso and two fixed legs as one static body."""
    h = layout.PELVIS_HEIGHT
    torso_half = (0.08, 0.075, (TORSO_TOP - h - 0.02) / 2)
    leg_half = (0.04, 0.04, h / 2)
    halves = [torso_half, leg_half, leg_half]
    centres = [(-0.03, 0, 0.02 + torso_half[2]), (-0.03, 0.1, -h / 2), (-0.03, -0.1, -h / 2)]
    col = p.createCollisionShapeArray([p.GEOM_BOX] * 3, halfExtents=halves,
                                      collisionFramePositions=centres, physicsClientId=client)
    vis = p.createVisualShapeArray([p.GEOM_BOX] * 3, halfExtents=halves,
                                   visualFramePositions=centres, rgbaColors=[DARK, GREY, GREY],
                                   physicsClientId=client)
    return p.createMultiBody(baseMass=0, baseCollisionShapeIndex=col, baseVisualShapeIndex=vis,
                             basePosition=[0, 0, h], physicsClientId=client)


def build_digit(client: int) -> Digit:
    return Digit(client, _torso(client), {s: _arm(client, s) for s in ("left", "right")})


JOINTS = (0, 1, 2, 3)  # an arm's revolute joints, shoulder to wrist


def set_joints(client: int, arm: Arm, q, velocities=None) -> None:
    v = (0.0,) * 4 if velocities is None else velocities
    p.resetJointStatesMultiDof(arm.body, JOINTS, [[float(x)] for x in q[:4]],
                               [[float(x)] for x in v[:4]], physicsClientId=client)


def joints(client: int, arm: Arm) -> np.ndarray:
    return np.array([s[0] for s in p.getJointStates(arm.body, range(4), physicsClientId=client)])


def cup_pose(client: int, arm: Arm):
    """World position of the cup's contact point and the hand's orientation."""
    state = p.getLinkState(arm.body, CUP_LINK, computeForwardKinematics=True,
                           physicsClientId=client)
    pos, orn = state[4], state[5]
    tip = p.multiplyTransforms(pos, orn, [0, 0, -CUP_LENGTH], [0, 0, 0, 1])[0]
    return np.array(tip), orn


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _shoulder_angles(a: np.ndarray) -> list[tuple[float, float]]:
    """(roll, pitch) pairs that point the upper arm along unit vector ``a``:
    a = Rx(roll) Ry(pitch) (0, 0, -1) = (-sin p, cos p sin r, -cos p cos r)."""
    p0 = math.asin(max(-1.0, min(1.0, -a[0])))
    return [(math.atan2(a[1], -a[2]), p0),
            (math.atan2(-a[1], a[2]), math.copysign(math.pi, p0) - p0)]


def _arm_angles(roll: float, pitch: float, d: np.ndarray) -> list[tuple[float, float]]:
    """(yaw, elbow) pairs that point the forearm along ``d`` given the shoulder's roll and
    pitch: in the pitched frame d' = Rz(yaw) Ry(elbow) (0, 0, -1)."""
    dl = (_rx(roll) @ _ry(pitch)).T @ d
    e = math.acos(max(-1.0, min(1.0, -dl[2])))
    if e < 1e-6:
        return [(0.0, 0.0)]
    # positive bend first: the side the forearm's zero is bent to
    return [(math.atan2(-dl[1], -dl[0]), e), (math.atan2(dl[1], dl[0]), -e)]


def ik_solutions(arm: Arm, contact, direction) -> list[np.ndarray]:
    """Every joint solution within the limits that puts the cup's contact point at
    ``contact`` with the forearm along unit vector ``direction`` (hand towards contact)."""
    d = np.asarray(direction, float)
    elbow = np.asarray(contact, float) - REACH * d
    a = elbow - arm.shoulder
    if abs(np.linalg.norm(a) - UPPER_ARM) > 1e-6:
        return []
    a, d = arm.frame.T @ (a / UPPER_ARM), arm.frame.T @ d  # in the robot's frame
    out = []
    for roll, pitch in _shoulder_angles(a):
        for yaw, bend in _arm_angles(roll, pitch, d):
            q = np.array([roll, pitch, yaw, bend - ELBOW_ZERO])
            if np.all(np.abs(q) <= LIMITS):
                out.append(q)
    return out


def inverse_kinematics(arm: Arm, contact, direction, near=None) -> np.ndarray | None:
    """The solution nearest ``near`` in joint space (the first without it), or None."""
    solutions = ik_solutions(arm, contact, direction)
    if not solutions:
        return None
    if near is None:
        return solutions[0]
    return min(solutions, key=lambda q: float(np.max(np.abs(q - near) / SPEEDS)))


def approach_directions(arm: Arm, contact, swivels) -> list[np.ndarray]:
    """Forearm directions that reach ``contact``: the circle of them (the arm's one spare
    degree of freedom, its swivel), sampled at ``swivels`` radians from the most downward."""
    v = np.asarray(contact, float) - arm.shoulder
    dist = np.linalg.norm(v)
    if dist < 1e-6 or dist > UPPER_ARM + REACH or dist < abs(UPPER_ARM - REACH):
        return []
    axis = v / dist
    cos_b = (dist ** 2 + REACH ** 2 - UPPER_ARM ** 2) / (2 * REACH * dist)
    down = np.array([0.0, 0.0, -1.0])
    perp = down - (down @ axis) * axis
    perp = perp / np.linalg.norm(perp) if np.linalg.norm(perp) > 1e-9 else np.array([1.0, 0, 0])
    side = np.cross(axis, perp)
    sin_b = math.sqrt(max(0.0, 1 - cos_b ** 2))
    return [cos_b * axis + sin_b * (math.cos(s) * perp + math.sin(s) * side) for s in swivels]


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def forward(arm: Arm, q) -> tuple[np.ndarray, np.ndarray]:
    """The cup's contact point and the forearm's direction at joints ``q`` (closed form)."""
    down = np.array([0.0, 0.0, -1.0])
    r0 = arm.frame @ _rx(q[0]) @ _ry(q[1])
    d = r0 @ _rz(q[2]) @ _ry(q[3] + ELBOW_ZERO) @ down
    return arm.shoulder + UPPER_ARM * (r0 @ down) + REACH * d, d


def move_contact(arm: Arm, q, target, iterations: int = 20) -> np.ndarray | None:
    """Joints near ``q`` that put the contact point at ``target``: damped least squares on
    the position (the spare degree of freedom stays near where it was); None if it fails."""
    q = np.array(q, float)
    target = np.asarray(target, float)
    for _ in range(iterations):
        x, _ = forward(arm, q)
        err = target - x
        if np.linalg.norm(err) < 1e-5:
            return q
        jac = np.empty((3, 4))
        for j in range(4):
            dq = np.zeros(4)
            dq[j] = 1e-6
            jac[:, j] = (forward(arm, q + dq)[0] - x) / 1e-6
        step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-4 * np.eye(3), err)
        q = np.clip(q + step, -LIMITS, LIMITS)
    return q if np.linalg.norm(target - forward(arm, q)[0]) < 1e-4 else None

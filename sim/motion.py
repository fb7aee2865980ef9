"""Arm motion: joint-space BiRRT (OMPL's RRTConnect) with pybullet collision checking, path
simplification, and time-parameterisation at Digit's joint speed limits.

The paper plans its pick and place motions with BiRRT (Section VI-D, "Continuous Variables").
A state is valid when the arm, and the item it holds, touch nothing: not the table, the tote,
the other items, the torso or the other arm. Each arm is its own pybullet body, so one
collision pass answers all of that; an arm cannot hit itself within its joint limits (the
elbow cannot fold back past the upper arm), and the held item is a body of its own.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field
from itertools import combinations

import numpy as np
from lesample.sim.quiet import import_pybullet

p = import_pybullet()  # noqa: E305 (without its banner on stderr)
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from lesample.sim.digit import CUP_LINK, LIMITS, SPEEDS, Arm, cup_pose, set_joints

ou.setLogLevel(ou.LogLevel.LOG_NONE)

PENETRATION = 1e-3  # m: contacts deeper than this are collisions
CLEARANCE = 0.012  # m: the held item keeps this far from everything (it sags on the suction)
PLAN_TIME = 1.0  # s of RRTConnect search per query before giving up
CHECK_STEP = 0.02  # rad: the longest joint step between checked states (1.5 cm at the hand)
GRIP_LINKS = (3, CUP_LINK)  # forearm and cup: the held item touches them by design

_seeded = False


def seed_ompl(seed: int) -> None:
    """Seed OMPL's sampler once per process (OMPL allows only that: later worlds in the
    same process continue the sequence, so a process's runs stay reproducible)."""
    global _seeded
    if not _seeded:
        ou.RNG.setSeed(int(seed) + 1)  # OMPL reads a seed of 0 as "pick one"
        _seeded = True


@dataclass
class Held:
    """An item carried on the cup: the cup's contact point is the centre of its top face and
    the gimbal keeps it at ``orientation`` in the world."""
    body: int
    height: float
    orientation: tuple[float, float, float, float]

    def pose_at(self, contact) -> tuple[list[float], tuple]:
        return [contact[0], contact[1], contact[2] - self.height / 2], self.orientation


@dataclass
class CollisionChecker:
    client: int
    arm: Arm
    held: Held | None = None
    ignore: set[int] = field(default_factory=set)  # bodies contact with which is allowed
    clearance: float = CLEARANCE  # around the held item
    checks: int = 0

    def place_held(self) -> None:
        if self.held is not None:
            position, orientation = self.held.pose_at(cup_pose(self.client, self.arm)[0])
            p.resetBasePositionAndOrientation(self.held.body, position, orientation,
                                              physicsClientId=self.client)

    def valid(self, q) -> bool:
        self.checks += 1
        set_joints(self.client, self.arm, q)
        self.place_held()
        p.performCollisionDetection(physicsClientId=self.client)
        held = self.held.body if self.held is not None else None
        for c in p.getContactPoints(bodyA=self.arm.body, physicsClientId=self.client):
            if c[8] < -PENETRATION and c[2] not in self.ignore and not (
                    c[2] == held and c[3] in GRIP_LINKS):
                return False
        if held is None:
            return True
        return self._held_clear(held)

    def _held_clear(self, held: int) -> bool:
        lo, hi = p.getAABB(held, physicsClientId=self.client)
        margin = max(self.clearance, 1e-4)
        near = p.getOverlappingObjects(np.subtract(lo, margin), np.add(hi, margin),
                                       physicsClientId=self.client) or []
        for body, link in near:
            if body == held or body in self.ignore or (body == self.arm.body
                                                       and link in GRIP_LINKS):
                continue
            points = p.getClosestPoints(held, body, margin, linkIndexB=link,
                                        physicsClientId=self.client)
            if any(c[8] < self.clearance - PENETRATION * (self.clearance == 0) for c in points):
                return False
        return True

    def edge_valid(self, a, b) -> bool:
        """Every state of the straight joint-space segment a-b valid, checked in bisection
        order (midpoints first), which finds a collision within the segment sooner."""
        states = interpolate(a, b)
        return all(self.valid(states[k]) for k in bisection_order(len(states) - 1))


def interpolate(a, b, step: float = CHECK_STEP) -> list[np.ndarray]:
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step)))
    return [a + (b - a) * k / n for k in range(n + 1)]


def bisection_order(n: int) -> list[int]:
    """The indices 1..n: n first (the end state), then the midpoints of ever finer halvings."""
    order, seen, spans = [n], {0, n}, [(0, n)]
    while spans:
        split = []
        for lo, hi in spans:
            mid = (lo + hi) // 2
            if mid not in seen:
                seen.add(mid)
                order.append(mid)
            if mid - lo > 1:
                split.append((lo, mid))
            if hi - mid > 1:
                split.append((mid, hi))
        spans = split
    return order


def path_states(waypoints, step: float = CHECK_STEP) -> list[np.ndarray]:
    """Every state a path passes through, at most ``step`` rad apart."""
    states = [np.asarray(waypoints[0], float)]
    for a, b in zip(waypoints, waypoints[1:]):
        states += interpolate(a, b, step)[1:]
    return states


def _space() -> ob.RealVectorStateSpace:
    space = ob.RealVectorStateSpace(4)
    bounds = ob.RealVectorBounds(4)
    for j in range(4):
        bounds.setLow(j, -float(LIMITS[j]))
        bounds.setHigh(j, float(LIMITS[j]))
    space.setBounds(bounds)
    return space


def _state(space, q):
    state = space.allocState()
    for j in range(4):
        state[j] = float(q[j])
    return state


def birrt(checker: CollisionChecker, start, goal, time_limit: float = PLAN_TIME):
    """A collision-free joint path from ``start`` to ``goal``, or None: the straight segment
    when it is free (a third of the motions in the packing scenes), else RRTConnect and greedy
    shortcutting. The arm is left at ``start``."""
    if checker.edge_valid(start, goal):
        checker.valid(start)
        return [np.asarray(start, float), np.asarray(goal, float)]
    with only_the_arm_collides(checker):
        path = _rrt_connect(checker, start, goal, time_limit)
    checker.valid(start)
    return path


@contextmanager
def only_the_arm_collides(checker: CollisionChecker):
    """While a motion is planned, Bullet skips the contacts between the other bodies (items on
    items, items on the table): a state's validity reads only the arm's and the held item's,
    and the resting contacts are four fifths of a collision pass at 20 items. Restored after,
    so the simulation is unchanged."""
    c = checker.client
    keep = {checker.arm.body} | ({checker.held.body} if checker.held is not None else set())
    others = [b for b in (p.getBodyUniqueId(i, physicsClientId=c)
                          for i in range(p.getNumBodies(physicsClientId=c))) if b not in keep]
    moving = [b for b in others if p.getDynamicsInfo(b, -1, physicsClientId=c)[0] > 0]
    fixed = [b for b in others if b not in moving]
    pairs = [*combinations(moving, 2), *((a, b) for a in moving for b in fixed)]
    for a, b in pairs:
        p.setCollisionFilterPair(a, b, -1, -1, 0, physicsClientId=c)
    try:
        yield
    finally:
        for a, b in pairs:
            p.setCollisionFilterPair(a, b, -1, -1, 1, physicsClientId=c)


def _rrt_connect(checker: CollisionChecker, start, goal, time_limit: float):
    space = _space()
    setup = og.SimpleSetup(space)
    setup.setStateValidityChecker(lambda s: checker.valid([s[0], s[1], s[2], s[3]]))
    setup.getSpaceInformation().setStateValidityCheckingResolution(
        CHECK_STEP / space.getMaximumExtent())
    setup.setStartAndGoalStates(_state(space, start), _state(space, goal))
    setup.setPlanner(og.RRTConnect(setup.getSpaceInformation()))
    solved = setup.solve(time_limit)
    path = None
    if solved and setup.haveExactSolutionPath():
        sol = setup.getSolutionPath()
        path = shortcut(checker, [np.array([sol.getState(i)[j] for j in range(4)])
                                  for i in range(sol.getStateCount())])
    return path


def shortcut(checker: CollisionChecker, path: list[np.ndarray]) -> list[np.ndarray]:
    """Greedy path simplification: from each kept waypoint, straight to the farthest later
    one it sees. (OMPL's PathSimplifier does better but costs more than the search itself
    on these short paths.)"""
    out, i = [path[0]], 0
    while i < len(path) - 1:
        j = next(j for j in range(len(path) - 1, i, -1)
                 if j == i + 1 or checker.edge_valid(path[i], path[j]))
        out.append(path[j])
        i = j
    return out


@dataclass
class Trajectory:
    """Waypoints and the times the arm passes them; between them every joint moves at a
    constant rate, the slowest joint of each segment at its speed limit (FACTS.md)."""
    waypoints: list[np.ndarray]
    times: list[float]

    @property
    def duration(self) -> float:
        return self.times[-1]

    def at(self, t: float) -> np.ndarray:
        k = int(np.searchsorted(self.times, t, side="right")) - 1
        if k >= len(self.waypoints) - 1:
            return self.waypoints[-1]
        k = max(k, 0)
        span = self.times[k + 1] - self.times[k]
        s = (t - self.times[k]) / span if span > 0 else 1.0
        return self.waypoints[k] + s * (self.waypoints[k + 1] - self.waypoints[k])


def time_parameterize(waypoints, speed_scale: float = 1.0) -> Trajectory:
    times = [0.0]
    for a, b in zip(waypoints, waypoints[1:]):
        times.append(times[-1] + float(np.max(np.abs(b - a) / (SPEEDS * speed_scale))))
    return Trajectory([np.asarray(w, float) for w in waypoints], times)

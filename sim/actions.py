"""Pick and place with the suction cups, as in the paper (Section VI-D): the grasp is computed
from the object's pose queried from the simulator, a top-down contact on its top face; a place
samples poses on the destination's axis-aligned bounding box and takes the first feasible one.

Digit's arm has 4 joints and no wrist, so a contact point fixes the arm up to one swivel
angle, and the forearm cannot always point straight down: we accept any approach within
APPROACH_CONE of vertical, the most vertical first. Moves between poses are BiRRT paths
(sim.motion); the last LIFT to and from a contact is a vertical line, followed by inverse
kinematics and checked for collisions (allowing the cup to touch the object it grasps; the
lift of a freshly grasped item is not re-checked with the item in the cup). Every sample is drawn from the episode's
seeded generator, and every failure comes back as a reason, never an exception.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from lesample.sim.quiet import import_pybullet

p = import_pybullet()  # noqa: E305 (without its banner on stderr)

from lesample.sim import digit, stance as stances
from lesample.sim.motion import CollisionChecker, Held, birrt, time_parameterize
from lesample.sim.stage import DT, Stage

APPROACH_CONE = stances.APPROACH_CONE  # widest forearm tilt from vertical we accept
SWIVELS = 24  # swivel angles tried per contact point
LIFT = 0.10  # m: pre-grasp and pre-place poses stand this high above the contact
HOVER = 0.016  # m: a placed item is released this far above its surface: the held item's
# top sits at the cup's contact point, and a cup tilted with the forearm sinks its rim up to
# CUP_RADIUS * sin(APPROACH_CONE) = 15 mm into it; released lower, the kinematic cup pins the
# item onto what is below and shoves it (it toppled s2's stack on the big can)
SEAL_GAP = 0.008  # m: the cup stops this far above a top face and the suction pulls the item up
# (a tilted cup pressed onto the face would shove the item)
PATH_TRIES = 5  # (contact, configuration) candidates given to BiRRT per action
ATTACH_TIME = 0.3  # s: the suction seals (ours)
RELEASE_TIME = 0.4  # s: vent and let the item settle (ours)
YAW_STAGE_SPEED = 3.0  # rad/s of the cup's yaw stage (ours: Digit has no wrist)
GRIP_FORCE = 1000.0  # N: the suction constraint's strength
# Fraction of the joint speed limits the arms move at: at the full limits (FACTS.md) the
# hand would pass 3 m/s and fling what it holds.
SPEED_SCALE = 0.5
STANCE_TRIES = 4  # other stances tried when the current one reaches nothing
CARRY_Z = 1.15  # m: a held item is carried on a walk at this height where it must be raised
MAX_JUMP = 0.35  # rad: the most one joint may turn between points 2 cm apart on a vertical move


@dataclass
class Grip:
    obj: str
    arm: digit.Arm
    constraint: int
    held: Held


@dataclass
class Outcome:
    success: bool
    failure: str | None = None
    robot_time: float = 0.0
    compute_time: float = 0.0


class Hands:
    """The two arms acting on a stage: the joint state they hold, the grip, the clock."""

    def __init__(self, stage: Stage, robot: digit.Digit, rng: np.random.Generator,
                 on_step=None):
        self.stage, self.robot, self.rng = stage, robot, rng
        self.client = stage.client
        self.q = {side: arm.home() for side, arm in robot.arms.items()}
        self.grip: Grip | None = None
        self.on_step = on_step
        self.robot_time = 0.0
        self.compute_time = 0.0
        self.stance = stances.HOME
        self.stances = stances.stances(stage.table_top)
        self.walks = 0  # base moves made

    # ---- moving the real (simulated) arm -------------------------------------------
    def _hold(self, moving: digit.Arm | None = None) -> None:
        """Both arms at their joints (only ``moving`` when given: the other stands still),
        the held item at its pose under the cup."""
        for side, arm in self.robot.arms.items():
            if moving is None or arm is moving:
                digit.set_joints(self.client, arm, self.q[side])
        if self.grip is not None:
            orn = digit.cup_pose(self.client, self.grip.arm)[1]
            child = p.multiplyTransforms([0, 0, 0], p.invertTransform([0, 0, 0], orn)[1],
                                         [0, 0, 0], self.grip.held.orientation)[1]
            p.changeConstraint(self.grip.constraint, jointChildPivot=[0, 0, -digit.CUP_LENGTH],
                               jointChildFrameOrientation=child, maxForce=GRIP_FORCE,
                               physicsClientId=self.client)
            # The cup and gimbal are stiff: the item sits at its ideal pose under the cup at
            # every step (the soft constraint alone lets it sag and trail the hand).
            tip = digit.cup_pose(self.client, self.grip.arm)[0]
            position, orientation = self.grip.held.pose_at(tip)
            p.resetBasePositionAndOrientation(self.grip.held.body, position, orientation,
                                              physicsClientId=self.client)
            p.resetBaseVelocity(self.grip.held.body, [0, 0, 0], [0, 0, 0],
                                physicsClientId=self.client)

    def _tick(self, moving: digit.Arm | None = None) -> None:
        self._hold(moving)
        if self.on_step is not None:
            self.on_step()

    def follow(self, arm: digit.Arm, waypoints) -> None:
        """Drive ``arm`` along ``waypoints`` at the joint speed limits, stepping physics."""
        traj = time_parameterize(waypoints, SPEED_SCALE)
        self._hold()
        t = 0.0
        while t < traj.duration:
            t = min(t + DT, traj.duration)
            self.q[arm.side] = traj.at(t)
            self._tick(arm)
            p.stepSimulation(physicsClientId=self.client)
        self.robot_time += traj.duration

    def dwell(self, seconds: float) -> None:
        for _ in range(max(1, int(round(seconds / DT)))):
            self._tick()
            p.stepSimulation(physicsClientId=self.client)
        self.robot_time += seconds

    def checker(self, arm: digit.Arm, ignore=()) -> CollisionChecker:
        """A checker with both arms where they are and the held item on ``arm``."""
        held = self.grip.held if self.grip is not None and self.grip.arm is arm else None
        other = [a for a in self.robot.arms.values() if a is not arm]
        for a in other:
            digit.set_joints(self.client, a, self.q[a.side])
        return CollisionChecker(self.client, arm, held, set(ignore))

    def arms_by_distance(self, point) -> list[digit.Arm]:
        arms = list(self.robot.arms.values())
        return sorted(arms, key=lambda a: float(np.linalg.norm(a.shoulder[:2] - point[:2])))

    # ---- configurations ---------------------------------------------------------------
    def configurations(self, arm: digit.Arm, contact):
        """(vertical path up from the contact, joints at the contact) pairs: swivels within
        the cone, most vertical first (the rest in a seeded order)."""
        swivels = self.rng.uniform(-math.pi, math.pi, SWIVELS)
        dirs = [d for d in digit.approach_directions(arm, contact, swivels)
                if math.acos(max(-1.0, min(1.0, -d[2]))) <= APPROACH_CONE]
        dirs.sort(key=lambda d: -d[2])
        for d in dirs:
            for q_at in digit.ik_solutions(arm, contact, d):
                path = vertical_path(arm, contact, q_at)
                if path is not None:
                    yield path, q_at

    def _timed(self, fn, *args):
        tick = time.perf_counter()
        try:
            return fn(*args)
        finally:
            self.compute_time += time.perf_counter() - tick

    def _start_checker(self, arm: digit.Arm) -> CollisionChecker:
        """The transit checker; where the arm already stands inside the held item's
        clearance (a neighbour close by), it keeps only the no-contact rule."""
        checker = self.checker(arm)
        if not checker.valid(self.q[arm.side]):
            checker.clearance = 0.0
        return checker

    def restore(self, arm: digit.Arm) -> None:
        """Put the arms, and the held item, back where they are after checking others."""
        self.checker(arm).valid(self.q[arm.side])
        self._hold()

    def plan_to(self, arm: digit.Arm, candidates, touching=()):
        """The first (up, at, extra) candidate, ``up`` the vertical path from the contact to
        the pose above it, that is collision-free and whose top BiRRT reaches from where the
        arm is: (path, up, extra), or the reason there is none."""
        tries, reason = 0, "no configuration within the approach cone"
        try:
            for up, q_at, extra in candidates:
                reason = "every configuration collides"
                if not self.checker(arm).valid(up[-1]):
                    continue
                near = self.checker(arm, touching)
                if not all(near.edge_valid(a, b) for a, b in zip(up, up[1:])):
                    continue
                path = birrt(self._start_checker(arm), self.q[arm.side], up[-1])
                tries += 1
                if path is not None:
                    return path, up, extra
                reason = "BiRRT found no path"
                if tries >= PATH_TRIES:
                    break
            return reason
        finally:
            self.restore(arm)

    # ---- the actions --------------------------------------------------------------------
    def pick(self, obj: str) -> Outcome:
        """Suction onto the top of ``obj`` at its simulator pose, lift it LIFT clear; from
        the current stance, or else from the first other stance that reaches it."""
        start = (self.robot_time, self.compute_time)
        position, _ = self.stage.pose(obj)
        lo, hi = self.stage.aabb(obj)
        contact = np.array([position[0], position[1], hi[2] + SEAL_GAP])
        body = self.stage.bodies[obj]

        def attempt():
            reasons = []
            for arm in self.arms_by_distance(contact):
                cands = ((up, at, None) for up, at in self.configurations(arm, contact))
                found = self._timed(self.plan_to, arm, cands, {body})
                if not isinstance(found, str):
                    return arm, found
                reasons.append(f"{arm.side} arm: {found}")
            return "; ".join(reasons)

        got = self.from_a_stance(contact, attempt)
        if isinstance(got, str):
            return self._done(start, f"cannot pick {obj}: {got}")
        arm, (path, up, _) = got
        self.follow(arm, path)
        self.follow(arm, up[::-1])
        self._attach(obj, arm, hi[2] - lo[2])
        self.dwell(ATTACH_TIME)
        self.follow(arm, up)
        return self._done(start)

    # ---- stances ------------------------------------------------------------------------
    def stance_order(self, point) -> list[stances.Stance]:
        """The current stance, then up to STANCE_TRIES others from which an arm reaches
        ``point`` (kinematically), the shortest walk first."""
        table = self.stage.table_top
        others = [s for s in self.stances if s != self.stance and stances.reaches(s, point)]
        others.sort(key=lambda s: stances.walk_length(self.stance, s, table))
        return [self.stance] + others[:STANCE_TRIES]

    def stand(self, where: stances.Stance) -> None:
        """Put the robot's bodies at ``where`` (no time passes: for planning, or a walk)."""
        self.robot.move_base(where.x, where.y, where.yaw)
        self._hold()

    def from_a_stance(self, point, attempt, carrying: digit.Arm | None = None):
        """``attempt()`` (a plan, or the reason there is none) from the current stance, else
        from the others of ``stance_order``; a plan found elsewhere walks there first. The
        carrying arm keeps its joints on the walk where that is collision-free at the new
        stance, else it is brought home first. Returns the plan or every reason."""
        origin, reasons = self.stance, []
        for where in self.stance_order(point):
            saved, carry = dict(self.q), None
            if where != origin:
                carry = self._carry(carrying, where, origin)
                if carry is None:
                    self.q = saved
                    self.stand(origin)
                    reasons.append(f"{_label(where)}: the held item cannot be carried there")
                    continue
            found = attempt()
            if where != origin:
                self.q = saved
                self.stand(origin)
            if not isinstance(found, str):
                if where != origin:
                    if carry:
                        self.follow(carrying, carry)
                    self.walk(where)
                return found
            reasons.append(f"{_label(where)}: {found}")
        return "; ".join(reasons)

    def _carry(self, arm: digit.Arm | None, where: stances.Stance, origin: stances.Stance):
        """Stand at ``where`` for planning, the carrying ``arm`` as it will arrive: [] when
        its joints are collision-free there as they are, else the path taken before the
        walk, the held item raised to CARRY_Z (above every stack and the tote's wall) or the
        arm brought home, whichever is collision-free at ``where``; None when neither is."""
        self.stand(where)
        if arm is None or self.checker(arm).valid(self.q[arm.side]):
            return []
        start = self.q[arm.side]
        for make in (self._raise, self._carry_home):
            self.q[arm.side] = start
            self.stand(origin)
            path = make(arm)
            if path is None:
                continue
            self.q[arm.side] = path[-1]
            self.stand(where)
            if self.checker(arm).valid(path[-1]):
                return path
        self.q[arm.side] = start
        self.stand(where)
        return None

    def _raise(self, arm: digit.Arm):
        """Joint waypoints that lift the held item straight up to CARRY_Z, checked for
        collisions; None where the arm cannot."""
        q = self.q[arm.side]
        contact = digit.forward(arm, q)[0]
        steps = max(1, int(np.ceil((CARRY_Z - contact[2]) / 0.03)))
        path = [q]
        for k in range(1, steps + 1):
            z = contact[2] + (CARRY_Z - contact[2]) * k / steps
            nxt = digit.move_contact(arm, path[-1], [contact[0], contact[1], z])
            if nxt is None or np.max(np.abs(nxt - path[-1])) > MAX_JUMP:
                return None
            path.append(nxt)
        checker = self._start_checker(arm)
        ok = all(checker.edge_valid(a, b) for a, b in zip(path, path[1:]))
        self.restore(arm)
        return path if ok else None

    def _carry_home(self, arm: digit.Arm):
        """A path that brings ``arm`` (and what it holds) home, [q] when it is there; None
        when there is none."""
        if np.allclose(self.q[arm.side], arm.home()):
            return [self.q[arm.side]]
        path = self._timed(birrt, self.checker(arm), self.q[arm.side], arm.home())
        self.restore(arm)
        return path

    def walk(self, where: stances.Stance) -> None:
        """The planar base move to ``where``: its walking time is robot time; physics runs
        for the standstill at the end (the items rest meanwhile; nothing touches them)."""
        seconds = stances.walk_time(self.stance, where, self.stage.table_top)
        self.stand(where)
        self.stance = where
        self.walks += 1
        self.dwell(stances.SETTLE)
        self.robot_time += seconds - stances.SETTLE

    def _attach(self, obj: str, arm: digit.Arm, height: float) -> None:
        body = self.stage.bodies[obj]
        _, orn = self.stage.pose(obj)
        yaw = p.getEulerFromQuaternion(orn)[2]
        level = p.getQuaternionFromEuler((0, 0, yaw))
        cid = p.createConstraint(body, -1, arm.body, digit.CUP_LINK, p.JOINT_FIXED, [0, 0, 0],
                                 [0, 0, height / 2], [0, 0, -digit.CUP_LENGTH],
                                 physicsClientId=self.client)
        self.grip = Grip(obj, arm, cid, Held(body, height, level))
        self._hold()

    def _done(self, start, failure: str | None = None) -> Outcome:
        return Outcome(failure is None, failure, self.robot_time - start[0],
                       self.compute_time - start[1])

    def place(self, spots, surface: int, point=None) -> Outcome:
        """Lower the held item onto the first feasible of ``spots`` (x, y, bottom z, yaw) on
        body ``surface``, release it, retreat and go home; from the current stance, or else
        from the first other stance that reaches ``point`` (the first spot's contact)."""
        start = (self.robot_time, self.compute_time)
        grip = self.grip
        if grip is None:
            return self._done(start, "the hand is empty")
        arm, held = grip.arm, grip.held
        original = held.orientation
        spots = list(spots)
        if not spots:
            return self._done(start, f"cannot place {grip.obj}: no free spot to sample")

        def candidates():
            for x, y, bottom, yaw in spots:
                held.orientation = p.getQuaternionFromEuler((0, 0, yaw))
                contact = (x, y, bottom + held.height + HOVER)
                for up, q_at in self.configurations(arm, contact):
                    yield up, q_at, yaw
                    break

        def attempt():
            found = self._timed(self.plan_to, arm, candidates(), {surface})
            held.orientation = original
            self.restore(arm)
            return found

        if point is None:
            x, y, bottom, _ = spots[0]
            point = (x, y, bottom + held.height + HOVER)
        found = self.from_a_stance(point, attempt, carrying=arm)
        if isinstance(found, str):
            return self._done(start, f"cannot place {grip.obj}: {found}")
        path, up, yaw = found
        turn = abs(_wrap(yaw - p.getEulerFromQuaternion(original)[2]))
        held.orientation = p.getQuaternionFromEuler((0, 0, yaw))
        self.dwell(turn / YAW_STAGE_SPEED)
        self.follow(arm, path)
        self.follow(arm, up[::-1])
        self.release()
        self.follow(arm, up)
        self.go_home(arm)
        return self._done(start)

    def release(self) -> None:
        p.removeConstraint(self.grip.constraint, physicsClientId=self.client)
        self.grip = None
        self.dwell(RELEASE_TIME)

    def go_home(self, arm: digit.Arm) -> bool:
        path = self._timed(birrt, self.checker(arm), self.q[arm.side], arm.home())
        self.restore(arm)
        if path is None:
            return False
        self.follow(arm, path)
        return True


def _label(where: stances.Stance) -> str:
    side = "far" if where.far else "near"
    return f"from the {side} side at y {where.y:+.2f}"


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def vertical_path(arm: digit.Arm, contact, q_at, steps: int = 5):
    """Joint waypoints that raise the contact point LIFT straight up from ``q_at``, each found
    from the one before; None where the arm cannot follow the line."""
    path = [np.asarray(q_at, float)]
    for k in range(1, steps + 1):
        q = digit.move_contact(arm, path[-1], np.asarray(contact, float) + [0, 0, LIFT * k / steps])
        if q is None or np.max(np.abs(q - path[-1])) > MAX_JUMP:
            return None
        path.append(q)
    return path

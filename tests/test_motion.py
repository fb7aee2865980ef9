"""The arm model and its motion planning, with real pybullet (DIRECT) and real OMPL."""

from __future__ import annotations

import numpy as np
import pybullet as p
import pytest

from lesample.core.scene import load_scene
from lesample.sim import digit
from lesample.sim.motion import (CHECK_STEP, birrt, bisection_order, only_the_arm_collides,
                                 path_states, time_parameterize)
from lesample.sim.pybullet_world import PybulletWorld


@pytest.fixture(scope="module")
def world():
    w = PybulletWorld(load_scene("s1"), seed=3)
    yield w
    w.close()


def test_inverse_kinematics_inverts_forward_kinematics(world):
    rng = np.random.default_rng(0)
    arm = world.robot.arms["left"]
    for _ in range(50):
        q = rng.uniform(-digit.LIMITS, digit.LIMITS)
        contact, direction = digit.forward(arm, q)
        digit.set_joints(world.client, arm, q)
        assert np.allclose(digit.cup_pose(world.client, arm)[0], contact, atol=1e-6)
        solution = digit.inverse_kinematics(arm, contact, direction, near=q)
        assert solution is not None
        assert np.allclose(digit.forward(arm, solution)[0], contact, atol=1e-6)
    world.hands.restore(arm)


def _goal_in_front(world, arm):
    ups = next(world.hands.configurations(arm, [0.33, 0.15 * arm.sign, 0.95]))[0]
    return ups[-1]


@pytest.mark.parametrize("side", ["left", "right"])
def test_birrt_path_is_collision_free_at_every_state(world, side):
    arm = world.robot.arms[side]
    start, goal = world.hands.q[side], _goal_in_front(world, arm)
    checker = world.hands.checker(arm)
    path = birrt(checker, start, goal)
    assert path is not None
    assert np.allclose(path[0], start) and np.allclose(path[-1], goal)
    states = path_states(path, CHECK_STEP / 2)
    assert len(states) > len(path)
    assert all(checker.valid(q) for q in states)
    assert all(np.all(np.abs(q) <= digit.LIMITS + 1e-9) for q in states)
    world.hands.restore(arm)


def _into_table(arm):
    """Joints that put the cup 2 cm into the table top, beside the tote."""
    point = [0.30, 0.45 * arm.sign, 0.78]
    for d in digit.approach_directions(arm, point, np.linspace(-3, 3, 60)):
        for q in digit.ik_solutions(arm, point, d):
            return q
    raise AssertionError("no configuration reaches the table")


def test_checker_sees_the_table():
    w = PybulletWorld(load_scene("s1"))
    try:
        arm = w.robot.arms["right"]
        checker = w.hands.checker(arm)
        assert checker.valid(arm.home())
        below = _into_table(arm)
        assert digit.forward(arm, below)[0][2] < 0.80
        assert not checker.valid(below)
    finally:
        w.close()


def test_time_parameterisation_respects_speed_limits():
    waypoints = [np.zeros(4), np.array([1.0, -0.5, 2.0, 0.3]), np.array([0.0, 0.5, 0.0, 0.3])]
    traj = time_parameterize(waypoints)
    # the slowest joint of each segment sets its duration: yaw 2 rad at 7.33 rad/s, then
    # pitch/roll 1 rad at 4.58 rad/s against yaw 2 rad at 7.33
    assert traj.times[1] == pytest.approx(2.0 / 7.33)
    assert traj.times[2] - traj.times[1] == pytest.approx(max(1 / 4.58, 2 / 7.33))
    ts = np.linspace(0, traj.duration, 400)
    qs = np.array([traj.at(t) for t in ts])
    speeds = np.abs(np.diff(qs, axis=0)) / np.diff(ts)[:, None]
    assert np.all(speeds <= digit.SPEEDS * 1.001)
    assert np.allclose(traj.at(traj.duration), waypoints[-1])


def test_no_path_into_the_table():
    w = PybulletWorld(load_scene("s1"))
    try:
        arm = w.robot.arms["right"]
        inside = _into_table(arm)
        assert birrt(w.hands.checker(arm), arm.home(), inside, time_limit=0.2) is None
        p.stepSimulation(physicsClientId=w.client)
    finally:
        w.close()


def test_bisection_order_checks_every_state_once_end_first():
    for n in range(1, 40):
        order = bisection_order(n)
        assert sorted(order) == list(range(1, n + 1))
        assert order[0] == n
    assert bisection_order(8)[:3] == [8, 4, 2]


def _contacts(client, body):
    p.performCollisionDetection(physicsClientId=client)
    return {c[2] for c in p.getContactPoints(bodyA=body, physicsClientId=client)}


def test_planning_skips_only_the_contacts_the_arm_does_not_need():
    """Inside only_the_arm_collides the arm still meets the table, and items no longer touch
    what they rest on; after it, they do again, and the scene stands as it stood."""
    w = PybulletWorld(load_scene("s1"))
    try:
        arm = w.robot.arms["right"]
        checker = w.hands.checker(arm)
        item = next(iter(w.bodies.values()))
        resting = _contacts(w.client, item)
        assert resting  # an item on the table touches it
        before = p.getBasePositionAndOrientation(item, physicsClientId=w.client)[0]
        with only_the_arm_collides(checker):
            assert not checker.valid(_into_table(arm))
            assert _contacts(w.client, item) == set()
        assert _contacts(w.client, item) == resting
        for _ in range(240):
            p.stepSimulation(physicsClientId=w.client)
        after = p.getBasePositionAndOrientation(item, physicsClientId=w.client)[0]
        assert np.linalg.norm(np.subtract(after, before)) < 1e-3
    finally:
        w.close()

"""The whole pipeline on pixels and physics: the trained detector perceives the head camera's
image, LESAMPLE plans with Fast Downward, the simulated Digit packs with BiRRT motions."""

import pytest

from lesample.loop.runner import EpisodeConfig, run_episode


@pytest.mark.slow
@pytest.mark.parametrize("perception", ["detector", "detector-masks"])
def test_lesample_packs_a_scene_from_images_in_pybullet(perception):
    """detector (the default): the segmenter finds the instances; an item it misses at the
    first look joins the belief when it is uncovered, and the scene packs."""
    events = []
    record = run_episode(EpisodeConfig(scene="s1", entropy=0.3, sim="pybullet",
                                       perception=perception, seed=0),
                         on_event=lambda kind, data: events.append((kind, data)))
    r = record.result
    assert r["success"] and r["items_packed"] == 8, r["arrangement_errors"]
    first_belief = next(data["belief"] for kind, data in events if kind == "belief")
    assert first_belief.provenance["perception"] == perception
    assert abs(first_belief.entropy - 0.3) < 0.005
    assert r["motion_time"] > 0 and r["robot_time"] > 0

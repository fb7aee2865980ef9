"""The detector calibration WEIGHTWISE learns from Validate's labels, and the method's own
promises: weight-only claims, no packing on a guess, a certain heavy item first."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lesample.core.calibration import Calibration, load_calibration, save_calibration, transform
from lesample.errors import FormatError
from lesample.loop.runner import EpisodeConfig, run_episode
from tests.conftest import run_cli


def _labels(temperature: float, swap: float, n: int, seed: int = 0) -> Calibration:
    """A detector whose reported confidences are p^T (normalised) when the truth is p (T > 1:
    too confident), and whose top two classes trade places with share ``swap``."""
    rng = np.random.default_rng(seed)
    cal = Calibration()
    for _ in range(n):
        logits = rng.normal(0.0, 2.0, 8)
        truth = np.exp(logits) / np.exp(logits).sum()
        reported = truth ** temperature / (truth ** temperature).sum()
        p = transform(reported[None], temperature, swap)[0]
        cal.observe(reported, int(rng.choice(8, p=p)))
    return cal


@pytest.mark.parametrize("temperature, swap", [(1.0, 0.0), (2.0, 0.0), (3.0, 0.0), (1.0, 0.5),
                                               (2.0, 0.25)])
def test_an_overconfident_detector_is_recovered(temperature, swap):
    """Within a factor 1.4 of the temperature and 0.12 of the swap share, from 500 labels."""
    fitted_t, fitted_s = _labels(temperature, swap, 500).fit()
    assert temperature / 1.4 <= fitted_t <= temperature * 1.4
    assert abs(fitted_s - swap) <= 0.12


def test_one_label_barely_moves_the_fit():
    for seed in range(8):
        temperature, swap = _labels(2.0, 0.0, 1, seed=seed).fit()
        assert 1 / 1.5 <= temperature <= 1.5 and swap <= 0.05


def test_a_calibration_file_round_trips_and_a_bad_one_is_one_line(tmp_path):
    cal = _labels(2.0, 0.0, 50)
    path = tmp_path / "cal.json"
    save_calibration(str(path), cal)
    back = load_calibration(str(path))
    assert back.observations == 50 and back.fit() == cal.fit()
    data = json.loads(path.read_text())
    data["loglik"][0][0] = "x"
    path.write_text(json.dumps(data))
    with pytest.raises(FormatError):
        load_calibration(str(path))
    result = run_cli("loop", "--scene", "s1", "-H", "0.3", "--sim", "symbolic", "--method",
                     "weightwise", "--calibration", path, "-q")
    assert result.returncode == 31 and result.stderr.count("\n") == 1


@pytest.mark.parametrize("recovery", ["hold", "put-back"])
def test_weightwise_wastes_no_action_where_the_others_do(recovery):
    """Swap noise at H 0.4: half the objects' top class is wrong. LESAMPLE and FF-Replan then
    fail Validate; WEIGHTWISE claims only near-certain weights and looks before it packs."""
    for seed in range(3):
        config = dict(scene="s3", entropy=0.4, noise="swap", seed=seed, recovery=recovery)
        mine = run_episode(EpisodeConfig(method="weightwise", **config)).result
        theirs = run_episode(EpisodeConfig(method="ffreplan", **config)).result
        assert mine["success"] and mine["wasted_actions"] == 0 and mine["mistakes"] == 0
        assert theirs["mistakes"] > 0
        if recovery == "put-back":
            assert theirs["wasted_actions"] >= 2


def test_weightwise_learns_across_episodes_through_the_loop(tmp_path):
    path = tmp_path / "cal.json"
    for seed in range(2):
        done = run_cli("loop", "--scene", "s2", "-H", "0.5", "--sim", "symbolic", "--noise",
                       "swap", "--method", "weightwise", "--calibration", path, "--seed", seed,
                       "-q")
        assert done.returncode == 0, done.stderr
    assert json.loads(path.read_text())["observations"] == 16  # 8 picks an episode


@pytest.mark.parametrize("value", ["nan", "inf", "-0.1", "1.5"])
def test_a_wrong_top_share_out_of_range_is_one_line(value):
    result = run_cli("loop", "--scene", "s1", "-H", "0.3", "--sim", "symbolic", "--wrong-top",
                     value, "-q")
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "--wrong-top" in result.stderr and "internal error" not in result.stderr


def test_a_look_that_confirms_the_plan_costs_no_plan_call():
    """go_on: after picking an uncertain item whose weight is the planned one, the plan goes
    on; the method decides again only when the weight is not. Same packing, fewer calls."""
    fewer = 0
    for seed in range(4):
        config = dict(scene="s2", entropy=0.4, noise="smooth", seed=seed, recovery="put-back")
        on = run_episode(EpisodeConfig(method="weightwise", **config)).result
        off = run_episode(EpisodeConfig(method="weightwise", method_options={"go_on": False},
                                        **config)).result
        assert on["success"] and off["success"]
        assert on["mistakes"] == off["mistakes"] == 0
        assert on["wasted_actions"] <= off["wasted_actions"]
        assert on["plan_calls"] <= off["plan_calls"]
        fewer += on["plan_calls"] < off["plan_calls"]
    assert fewer >= 2

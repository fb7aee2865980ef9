"""The report's statistics and claims on small hand-made results, whose answers are known."""

from __future__ import annotations

import json
import math

import pytest

from lesample.errors import FormatError
from lesample.experiment.results import ResultsFile
from lesample.loop.record import RunRecord
from lesample.report import claims
from lesample.report.stats import mean_ci, t975, verdict_less, wilson
from lesample.report.tables import rows


def _result(total: float, mistakes: int, success: bool = True, actions: int = 16) -> dict:
    return {"success": success, "items_packed": 8, "items_total": 8, "mistakes": mistakes,
            "actions": actions, "failed_actions": 0, "plan_calls": 1 + mistakes, "decisions": 1,
            "planning_time": 0.1, "motion_time": 0.0, "robot_time": total - 0.1,
            "episode_time": total, "wall_time": 0.1, "time_per_action": total / actions,
            "timed_out": False, "wasted_actions": actions - 16, "validated": True}


def _record(method: str, run: int, total: float, mistakes: int, **kw) -> RunRecord:
    return RunRecord(method=method, scene="s1", entropy=0.4, noise="confuse", seed=run,
                     result=_result(total, mistakes, **kw), run=run, key=f"{method}|{run}")


def _tasks(n: int, lesample_total, ffreplan_total, mistakes=(1, 1)):
    return [r for k in range(n) for r in (
        _record("lesample", k, lesample_total(k), mistakes[0]),
        _record("ffreplan", k, ffreplan_total(k), mistakes[1]))]


def _claim(found, text):
    return next(c for c in found if c.text == text)


def test_interval_and_quantiles_match_the_tables():
    assert t975(1) == 12.706 and t975(10) == 2.228 and t975(1000) == pytest.approx(1.96, abs=1e-3)
    ci = mean_ci([1.0, 2.0, 3.0])  # sd 1, n 3: half-width 4.303 / sqrt(3)
    assert ci.mean == 2.0 and ci.high - 2.0 == pytest.approx(4.303 / math.sqrt(3))
    lo, hi = wilson(0, 10)  # the Wilson interval of 0/10: [0, 0.2775]
    assert lo == 0.0 and hi == pytest.approx(0.2775, abs=1e-4)
    lo, hi = wilson(5, 10)
    assert lo == pytest.approx(0.2366, abs=1e-4) and hi == pytest.approx(0.7634, abs=1e-4)


def test_a_consistent_advantage_holds_and_a_tie_does_not():
    data = rows(_tasks(8, lambda k: 100.0 + k, lambda k: 110.0 + k + 0.1 * (k % 3)))
    found = claims.low_entropy_claims(data, "confuse")
    assert _claim(found, "LESAMPLE has the least total time").holds is True
    tie = _claim(found, "FF-Replan makes more mistakes than LESAMPLE")
    assert tie.holds is False and "n = 8" in tie.evidence and "paired t" in tie.evidence


def test_the_other_way_round_does_not_hold():
    data = rows(_tasks(8, lambda k: 120.0 + k, lambda k: 110.0 + k, mistakes=(3, 1)))
    found = claims.low_entropy_claims(data, "confuse")
    assert _claim(found, "LESAMPLE has the least total time").holds is False
    assert _claim(found, "FF-Replan makes more mistakes than LESAMPLE").holds is False


def test_too_few_pairs_is_not_enough_data():
    data = rows(_tasks(3, lambda k: 100.0 + k, lambda k: 150.0 + k))
    found = claims.low_entropy_claims(data, "confuse")
    assert _claim(found, "LESAMPLE has the least total time").holds is None
    assert "not enough data" in claims.markdown(found)


def test_noisy_differences_straddling_zero_do_not_hold():
    diffs = mean_ci([5.0, -6.0, 4.0, -5.0, 6.0, -4.0])
    assert diffs.low < 0 < diffs.high and verdict_less(diffs) is False


def test_a_record_round_trips_and_a_damaged_one_names_its_line_and_field(tmp_path):
    path = tmp_path / "r.jsonl"
    good = _record("lesample", 0, 100.0, 0)
    bad = good.to_dict()
    bad["result"]["episode_time"] = float("nan")
    path.write_text(json.dumps(good.to_dict()) + "\n" + json.dumps(bad) + "\n")
    with pytest.raises(FormatError) as err:
        ResultsFile(path).runs()
    assert "line 2" in str(err.value) and "result.episode_time" in str(err.value)
    path.write_text(json.dumps(good.to_dict()) + "\n")
    assert ResultsFile(path).runs() == [good]


def test_an_older_records_trace_is_read_only_when_it_must_be_and_checked(tmp_path):
    """put_downs counted in the result: the trace is not read (a null step in it is the
    trace's business); an older record without the count must have a list of steps."""
    path = tmp_path / "r.jsonl"
    record = _record("lesample", 0, 100.0, 0).to_dict()
    record["result"].update(put_downs=0, trace=[{"action": "(pick o1)"}, None])
    path.write_text(json.dumps(record) + "\n")
    assert [r.values["put_downs"] for r in rows(ResultsFile(path).runs())] == [0]
    del record["result"]["put_downs"]
    path.write_text(json.dumps(record) + "\n")
    with pytest.raises(FormatError) as err:
        ResultsFile(path).runs()
    assert "line 1" in str(err.value) and "result.trace" in str(err.value)


def test_wasted_actions_count_for_packed_episodes_only(tmp_path):
    """An episode that stopped early took fewer actions than the fewest that pack: its count
    (negative in records of 2026-12-15) is not read, and a packed one's negative is an error."""
    path = tmp_path / "r.jsonl"
    failed = _record("lesample", 0, 100.0, 0, success=False, actions=9).to_dict()
    packed = _record("lesample", 1, 100.0, 0, actions=18).to_dict()
    path.write_text(json.dumps(failed) + "\n" + json.dumps(packed) + "\n")
    found = rows(ResultsFile(path).runs())
    assert [r.values.get("wasted_actions") for r in found] == [None, 2]
    packed["result"]["wasted_actions"] = -7
    path.write_text(json.dumps(packed) + "\n")
    with pytest.raises(FormatError) as err:
        ResultsFile(path).runs()
    assert "result.wasted_actions" in str(err.value)


def test_the_report_names_the_detector_weights_its_episodes_perceived_with():
    """The protocol sentence names each record's weights digest, and the command that asks
    for the same episodes again passes their weights file."""
    from lesample.report.document import bench_command, protocol_sentence

    plain = _record("lesample", 0, 100.0, 0)
    mine = _record("lesample", 1, 100.0, 0)
    mine.versions = {"detector_weights": "0123456789abcdef"}
    mine.config = {"sim": "pybullet", "perception": "detector", "weights": "mine.pt"}
    assert "(detector weights 0123456789abcdef)" in protocol_sentence([plain, mine])
    assert "detector weights" not in protocol_sentence([plain])
    assert "--perception detector --weights mine.pt --fd" in bench_command([mine], "r.jsonl")
    assert "--weights" not in bench_command([plain], "r.jsonl")

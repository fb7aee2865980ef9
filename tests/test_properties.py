"""Property-based: generated scenes, beliefs, plans, PDDL problems, observations, results
files, option values and output paths thrown at every command in-process (tests/fuzzing.py).
Each run must exit with a code its help documents (never 1, the internal error), print one
line naming the file on a failure, no traceback, and leave no partial or modified file.
``bench/fuzz.py`` runs the same cases by the ten thousand."""

import pytest
from hypothesis import HealthCheck, given, settings

from tests import fuzzing

PROFILE = settings(max_examples=40, deadline=None, database=None,
                   suppress_health_check=list(HealthCheck))


@pytest.mark.parametrize("kind", list(fuzzing.CASES))
def test_every_command_keeps_its_promises(kind):
    @PROFILE
    @given(fuzzing.CASES[kind])
    def check(case):
        assert fuzzing.run_case(case) == [], case.describe()

    check()


def test_the_documented_codes_are_read_from_the_help():
    assert fuzzing.documented("update") == {0, 2, 30, 31, 130}
    assert {10, 11, 20, 21, 32, 40, 41} <= fuzzing.documented("plan")
    assert 12 not in fuzzing.documented("plan") and 14 in fuzzing.documented("loop")


def test_the_judge_catches_what_it_must(tmp_path):
    """The checks themselves can fail: an internal error, two lines, a left-behind file."""
    from click.testing import CliRunner, Result

    case = fuzzing.Case("sample", ["{d}/b.json"], {"b.json": b"{}"})

    def result(code, stderr):
        return Result(runner=CliRunner(), stdout_bytes=b"", stderr_bytes=stderr.encode(),
                      output_bytes=b"", return_value=None, exit_code=code, exception=None)

    ok = fuzzing.judge(case, result(31, f"lesample: error: {tmp_path}/b.json: bad\n"),
                       {"b.json": b"{}"}, {"b.json": b"{}"}, tmp_path, "-")
    assert ok == []
    bad = fuzzing.judge(case, result(1, "lesample: error: internal error: KeyError\n"),
                        {"b.json": b"{}"}, {"b.json": b"{}", "left.txt": b"x"}, tmp_path, "-")
    assert any(p.startswith("internal error") for p in bad)
    assert any("left files" in p for p in bad)
    two = fuzzing.judge(case, result(31, "warning\nlesample: error: b.json: bad\n"),
                        {"b.json": b"{}"}, {"b.json": b"{x"}, tmp_path, "-")
    assert any("exactly one line" in p for p in two) and any("changed" in p for p in two)
    odd = fuzzing.Case("show", ["s3", "-o", "--seed"])
    named = fuzzing.judge(odd, result(30, "lesample: error: --seed: expected a .png file\n"),
                          {}, {}, tmp_path, "-")
    assert named == []
    unnamed = fuzzing.judge(odd, result(30, "lesample: error: expected a .png file\n"),
                            {}, {}, tmp_path, "-")
    assert any("names no file" in p for p in unnamed)

"""Generated inputs for every command, run in-process, and what must hold of each run.

A *case* is a command line with the files it reads (scenes, beliefs, plans, PDDL problems,
observations, results files: shipped ones mutated, or made up) and an output path (a fresh
file, or one of the paths a user gets wrong). ``run_case`` writes the files to a fresh folder,
runs ``lesample.cli.main`` through click's CliRunner and returns the problems found:

* the exit code is one the command documents (its help's "Exit codes") and never 1;
* a non-zero exit prints exactly one line on stderr, ``lesample: error|stopped: ...``, with
  no traceback, naming the file for a file or format error;
* the input files are unchanged, a failed command leaves no file behind, no temporary file
  is ever left, and a successful one writes only its outputs.

``tests/test_properties.py`` runs a few hundred cases; ``bench/fuzz.py`` runs 10,000.
"""

from __future__ import annotations

import copy
import json
import os
import re
import stat
import tempfile
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import yaml
from click.testing import CliRunner
from hypothesis import strategies as st

from lesample.cli import SUBCOMMANDS, main

ROOT = Path(__file__).resolve().parents[1]
S1 = (ROOT / "problems" / "s1.yaml").read_text()

# --- the material the mutations start from ----------------------------------------------------


def _invoke(args, stdin=None):
    return CliRunner().invoke(main, [str(a) for a in args], input=stdin)


@lru_cache(maxsize=1)
def base() -> dict[str, str]:
    """A belief, problem, plan, observation and results record of s1, made by the CLI."""
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        _invoke(["perceive", "--scene", "s1", "--entropy", "0.4", "--seed", "3", "-o", d / "b.json"])
        _invoke(["sample", d / "b.json", "--seed", "3", "-o", d / "p.pddl"])
        _invoke(["plan", d / "p.pddl", "-o", d / "plan.txt"])
        _invoke(["execute", d / "plan.txt", "--state", "s1", "--sim", "symbolic",
                 "-o", d / "obs.json", "--state-out", d / "next.yaml"])
        _invoke(["bench", "--methods", "lesample", "--scenes", "s1", "--entropies", "0.3",
                 "--runs", "1", "-o", d / "r.jsonl"])
        return {name: (d / name).read_text() for name in
                ("b.json", "p.pddl", "plan.txt", "obs.json", "next.yaml", "r.jsonl")}


@lru_cache(maxsize=None)
def documented(command: str) -> frozenset[int]:
    """The exit codes ``lesample COMMAND --help`` lists."""
    text = " ".join(_invoke([command, "--help"]).stdout.split())
    listed = text.split("Exit codes:", 1)[1]
    return frozenset(int(c) for c in re.findall(r"(?:^|;)\s*(\d+) ", listed))


# --- values a user (or a broken file) may put anywhere ----------------------------------------

SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-10, 10), st.integers(), st.integers(10 ** 12, 10 ** 30),
    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=12),
    st.sampled_from(["o1", "o2", "box", "hand", "table", "sugar_box", "slot1", "-1", "nan",
                     "pudding_box", "", "\n", "é", "lesample-belief", "lesample-scene"]))
JSONISH = st.recursive(SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=8)


def _paths(value, prefix=()):
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _paths(v, prefix + (i,))


@st.composite
def mutated(draw, document):
    """``document`` (JSON-like) with one to three places replaced, deleted or added to."""
    doc = copy.deepcopy(document)
    for _ in range(draw(st.integers(1, 3))):
        places = list(_paths(doc))
        where = draw(st.sampled_from(places))
        if not where:
            if draw(st.integers(0, 9)) == 0:
                doc = draw(JSONISH)
            continue
        parent = doc
        for key in where[:-1]:
            parent = parent[key]
        action = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
        if action == "delete":
            del parent[where[-1]]
        elif action == "add" and isinstance(parent, dict):
            parent[draw(st.text(max_size=6))] = draw(JSONISH)
        elif action == "add" and isinstance(parent, list):
            parent.append(copy.deepcopy(draw(st.sampled_from(parent))) if parent else draw(JSONISH))
        else:
            parent[where[-1]] = draw(JSONISH)
    return doc


@st.composite
def mangled_text(draw, text: str):
    """``text`` with a few characters, lines or bytes cut, doubled or replaced."""
    lines = text.splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 3))):
        if not lines:
            break
        k = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["drop", "dup", "cut", "junk"]))
        if op == "drop":
            del lines[k]
        elif op == "dup":
            lines.insert(k, lines[k])
        elif op == "cut":
            lines[k] = lines[k][:draw(st.integers(0, len(lines[k])))]
        else:
            lines[k] = draw(st.text(max_size=30)) + "\n"
    return "".join(lines)


def as_bytes_variants(text: str):
    """A text as written, or damaged on the way: another encoding, a bad byte, cut short."""
    return st.one_of(
        st.just(text.encode()), st.just(text.encode()),
        st.just(text.encode("utf-16")), st.just(text.encode()[:len(text) // 2]),
        st.binary(max_size=40).map(lambda junk: text.encode() + junk))


def json_file(document):
    return st.one_of(mutated(document).map(lambda d: json.dumps(d).encode()),
                     mangled_text(json.dumps(document, indent=2)).map(str.encode),
                     as_bytes_variants(json.dumps(document)),
                     st.just(("[" * 50_000 + "]" * 50_000).encode()))


def yaml_file(document):
    def dump(d):
        try:
            return yaml.safe_dump(d, allow_unicode=True).encode()
        except yaml.YAMLError:
            return b"{}"

    return st.one_of(mutated(document).map(dump), mangled_text(S1).map(str.encode),
                     as_bytes_variants(S1),
                     st.just(b"a: &a [x, x, x, x]\nb: &b [*a, *a, *a, *a]\nname: [*b, *b]\n"),
                     st.just(S1.replace("slots: 4", "slots: " + "7" * 5000).encode()))


NUMBERS = st.one_of(st.sampled_from(["nan", "inf", "-inf", "-1", "0", "1", "0.5", "1e309", "abc",
                                     "", "4294967296", "-0", "0x10", "1" * 40, "0.3", "2"]),
                    st.floats(allow_nan=True).map(repr), st.integers(-5, 10 ** 6).map(str))


# --- output paths -------------------------------------------------------------------------------

OUTPUT_KINDS = ["fresh", "fresh", "fresh", "nested/fresh", "existing-file", "dir", "empty",
                "parent-is-file", "proc", "dangling-link", "link-to-file", "stdout", "device"]


def output_path(kind: str, d: Path) -> str:
    """Make the situation ``kind`` names in ``d`` and return the output path for it."""
    if kind == "fresh":
        return str(d / "out.txt")
    if kind == "nested/fresh":
        return str(d / "new" / "folder" / "out.txt")
    if kind == "existing-file":
        (d / "old.txt").write_text("a user's file\n")
        return str(d / "old.txt")
    if kind == "dir":
        (d / "adir").mkdir(exist_ok=True)
        return str(d / "adir")
    if kind == "empty":
        return ""
    if kind == "parent-is-file":
        (d / "afile").write_text("x\n")
        return str(d / "afile" / "out.txt")
    if kind == "proc":
        return "/proc/self/lesample-out.txt"
    if kind == "dangling-link":
        (d / "dangling").symlink_to(d / "target.txt")
        return str(d / "dangling")
    if kind == "link-to-file":
        (d / "real.txt").write_text("old\n")
        (d / "link").symlink_to(d / "real.txt")
        return str(d / "link")
    if kind == "device" and os.geteuid() == 0:
        os.mknod(d / "null", 0o666 | stat.S_IFCHR, os.makedev(1, 3))
        return str(d / "null")
    return "-"


# --- cases --------------------------------------------------------------------------------------

@dataclass
class Case:
    command: str
    args: list[str]  # "{d}" is the case's folder, "{out}" its output path
    files: dict[str, bytes] = field(default_factory=dict)
    output: str = "fresh"
    stdin: bytes | None = None

    def describe(self) -> str:
        sizes = {k: len(v) for k, v in self.files.items()}
        return f"lesample {self.command} {' '.join(self.args)}  files {sizes}  output {self.output}"


def _option(name, good):
    """An option left out or with a good value (mostly, so that cases reach past the command
    line), or with a generated one."""
    return st.sampled_from(["out", "good", "good", "bad"]).flatmap(
        lambda kind: st.just([]) if kind == "out" else st.just([name, good]) if kind == "good"
        else NUMBERS.map(lambda v: [name, v]))


def _flat(parts):
    return [a for part in parts for a in part]


@st.composite
def perceive_case(draw):
    scene = draw(st.one_of(st.just(S1.encode()), yaml_file(yaml.safe_load(S1))))
    keep = draw(st.one_of(st.just([]), json_file(json.loads(base()["b.json"])).map(
        lambda b: ["--keep", "{d}/keep.json", b])))
    files = {"scene.yaml": scene}
    if keep:
        files["keep.json"] = keep.pop()
    args = ["--scene", draw(st.sampled_from(["{d}/scene.yaml", "s2", "s9", "{d}"]))]
    args += draw(_option("--entropy", "0.4")) or ["--entropy", "0.3"]
    args += draw(_option("--seed", "2")) + draw(st.sampled_from([[], ["--noise", "smooth"],
                                                               ["--noise", "loud"]])) + keep
    return Case("perceive", args + ["-o", "{out}"], files, draw(st.sampled_from(OUTPUT_KINDS)))


@st.composite
def sample_case(draw):
    belief = draw(json_file(json.loads(base()["b.json"])))
    args = ["{d}/b.json"] + draw(_option("--seed", "5")) + draw(
        st.sampled_from([[], ["--mode", "argmax"], ["--mode", "best"]]))
    return Case("sample", args + ["-o", "{out}"], {"b.json": belief},
                draw(st.sampled_from(OUTPUT_KINDS)))


@st.composite
def plan_case(draw):
    problem = draw(st.one_of(st.just(base()["p.pddl"]), mangled_text(base()["p.pddl"]),
                             st.text(max_size=60)))
    args = ["{d}/p.pddl"] + draw(_option("--time-limit", "20")) + draw(st.sampled_from(
        [[], ["--search", "astar(blind())"], ["--search", "astar(nope())"],
         ["--alias", "lama-first"], ["--alias", "nope"], ["--memory-limit", "8"]]))
    return Case("plan", args + ["-o", "{out}"], {"p.pddl": problem.encode()},
                draw(st.sampled_from(OUTPUT_KINDS)))


@st.composite
def plan_text(draw):
    steps = [ln for ln in base()["plan.txt"].splitlines() if ln.startswith("(")]
    words = ["pick", "unstack", "unpack", "put-down", "pack-heavy", "pack-light", "fly"]
    made = st.lists(st.tuples(st.sampled_from(words), st.lists(st.sampled_from(
        ["o1", "o2", "o3", "o8", "o9", "slot1", "slot9", "table"]), max_size=3)), max_size=12)
    lines = draw(st.one_of(st.just(steps), st.lists(st.sampled_from(steps), max_size=20),
                           made.map(lambda m: [f"({w} {' '.join(a)})" for w, a in m])))
    header = draw(st.one_of(st.just(base()["plan.txt"].splitlines()[0]),
                            JSONISH.map(lambda h: ";; lesample-hypothesis " + json.dumps(h)),
                            st.just("")))
    return "\n".join([header, *lines]) + "\n"


@st.composite
def execute_case(draw):
    files = {"plan.txt": draw(st.one_of(st.just(base()["plan.txt"]), plan_text(),
                                        mangled_text(base()["plan.txt"])).map(str.encode))}
    state = draw(st.sampled_from(["s1", "{d}/state.yaml"]))
    if state != "s1":
        files["state.yaml"] = draw(yaml_file(yaml.safe_load(base()["next.yaml"])))
    args = ["{d}/plan.txt", "--state", state, "--sim", "symbolic", "-o", "{out}"]
    args += draw(st.sampled_from([[], ["--state-out", "{d}/next.yaml"], ["--state-out", "{out}"],
                                  ["--record", "{d}/x.mp4"], ["--seed", "-3"]]))
    return Case("execute", args, files, draw(st.sampled_from(OUTPUT_KINDS)))


@st.composite
def update_case(draw):
    belief = draw(st.one_of(st.just(base()["b.json"].encode()),
                            json_file(json.loads(base()["b.json"]))))
    obs = draw(st.one_of(st.just(base()["obs.json"].encode()),
                         json_file(json.loads(base()["obs.json"]))))
    return Case("update", ["{d}/b.json", "{d}/obs.json", "-o", "{out}"],
                {"b.json": belief, "obs.json": obs}, draw(st.sampled_from(OUTPUT_KINDS)))


@st.composite
def loop_case(draw):
    scene = draw(st.one_of(st.just(S1.encode()), yaml_file(yaml.safe_load(S1))))
    args = ["--scene", "{d}/scene.yaml", "--sim", "symbolic", "-q", "--json-out", "{out}"]
    args += draw(_option("--entropy", "0.5")) or ["--entropy", "0.5"]
    args += draw(_option("--seed", "1")) + draw(_option("--timeout", "300"))
    args += draw(st.sampled_from([[], ["--method", "ffreplan"], ["--method", "nope"],
                                  ["--planner", "/bin/false"], ["--snapshot", "{d}/s.png"],
                                  ["--search", "astar(nope())"], ["--perception", "detector"]]))
    return Case("loop", args, {"scene.yaml": scene}, draw(st.sampled_from(OUTPUT_KINDS)))


@st.composite
def report_case(draw):
    record = json.loads(base()["r.jsonl"])
    lines = draw(st.lists(st.one_of(st.just(record), mutated(record)), min_size=1, max_size=3))
    text = "".join(json.dumps(r) + "\n" for r in lines).encode()
    text = draw(st.one_of(st.just(text), as_bytes_variants(text.decode()),
                          st.just(text + b'{"key": "tor')))
    return Case("report", ["{d}/r.jsonl", "--no-figures", "-o", "{out}"], {"r.jsonl": text},
                draw(st.sampled_from(OUTPUT_KINDS)))


@st.composite
def bench_case(draw):
    """Mostly refused before any episode (bad lists, bad results files); a valid one runs
    one symbolic episode."""
    record = base()["r.jsonl"]
    existing = draw(st.one_of(st.just(None), st.just(record.encode()),
                              st.just(record.rstrip("\n").encode()), st.just(b"my notes\n"),
                              as_bytes_variants(record)))
    files = {"r.jsonl": existing} if existing is not None else {}
    args = ["--runs", "1", "-o", "{d}/r.jsonl" if existing is not None else "{out}"]
    args += ["--methods", draw(st.sampled_from(["lesample", "nope", "lesample,,", "all"]))]
    args += ["--scenes", draw(st.sampled_from(["s1", "s1,s9", "{d}", "nope"]))]
    args += ["--entropies", draw(st.one_of(st.sampled_from(["0.3", "abc", "5", "-1", "nan", ","]),
                                           NUMBERS))]
    if "all" in args:
        args[args.index("all")] = "nope"  # five methods are too slow for a fuzz case
    return Case("bench", args, files, draw(st.sampled_from(OUTPUT_KINDS)))


@st.composite
def capture_case(draw):
    """Only its output paths and bad scenes: a render is slow."""
    scene = draw(yaml_file(yaml.safe_load(S1)).filter(lambda b: b != S1.encode()))
    return Case("capture", ["--scene", "{d}/scene.yaml", "-o", "{out}"], {"scene.yaml": scene},
                draw(st.sampled_from([k for k in OUTPUT_KINDS if k not in ("fresh", "nested/fresh",
                                      "existing-file", "dangling-link", "link-to-file")])))


@st.composite
def options_case(draw):
    """Any command with generated option values (only refusals: no valid run is slow)."""
    command = draw(st.sampled_from([c for c in SUBCOMMANDS if c not in ("bench", "loop",
                                                                       "train-detector")]))
    words = draw(st.lists(st.one_of(NUMBERS, st.sampled_from(
        ["--seed", "--entropy", "--time-limit", "-o", "--mode", "--state", "--nope", "-",
         "--scene", "--help"])), max_size=6))
    return Case(command, words, {}, "fresh")


CASES = {"perceive": perceive_case(), "sample": sample_case(), "plan": plan_case(),
         "execute": execute_case(), "update": update_case(), "loop": loop_case(),
         "report": report_case(), "bench": bench_case(), "capture": capture_case(),
         "options": options_case()}
WEIGHTS = {"perceive": 4, "sample": 4, "plan": 1, "execute": 3, "update": 4, "loop": 1,
           "report": 3, "bench": 1, "capture": 1, "options": 3}


def cases(kinds=None):
    """A case of one of ``kinds`` (all by default), drawn in proportion to WEIGHTS."""
    kinds = list(kinds or CASES)
    return st.sampled_from([k for k in kinds for _ in range(WEIGHTS[k])]).flatmap(CASES.get)


# --- running one case and judging it ------------------------------------------------------------

def _snapshot(folder: Path) -> dict[str, bytes]:
    out = {}
    for path in sorted(folder.rglob("*")):
        rel = str(path.relative_to(folder))
        if path.is_symlink():
            out[rel] = b"<link>" + os.readlink(path).encode()
        elif path.is_file():
            out[rel] = path.read_bytes()
        else:
            out[rel] = b"<" + str(stat.S_IFMT(path.lstat().st_mode)).encode() + b">"
    return out


LAST_CODES: list[int] = []  # the exit code of every case run (bench/fuzz.py tallies them)


def run_case(case: Case) -> list[str]:
    """Run ``case`` in a fresh folder; the problems found (empty when all is well)."""
    with tempfile.TemporaryDirectory(prefix="lesample-fuzz-") as tmp:
        d = Path(tmp)
        for name, data in case.files.items():
            (d / name).write_bytes(data)
        out = output_path(case.output, d)
        args = [a.replace("{d}", str(d)).replace("{out}", out) for a in case.args]
        before = _snapshot(d)
        here = os.getcwd()
        os.chdir(d)  # a relative path the command makes up lands where it is judged
        try:
            result = CliRunner().invoke(main, [case.command, *args], input=case.stdin)
        finally:
            os.chdir(here)
        after = _snapshot(d)
        LAST_CODES.append(result.exit_code)
        problems = judge(case, result, before, after, d, out)
        if problems and problems[0].startswith("internal") and os.environ.get("LESAMPLE_FUZZ_TRACE"):
            import traceback

            os.environ["LESAMPLE_DEBUG"] = "1"
            try:
                again = CliRunner().invoke(main, [case.command, *args], input=case.stdin)
            finally:
                del os.environ["LESAMPLE_DEBUG"]
            if again.exc_info:
                problems.append("".join(traceback.format_exception(*again.exc_info))[-1500:])
        return problems


def judge(case, result, before, after, d: Path, out: str) -> list[str]:
    problems = []
    code, stderr = result.exit_code, result.stderr
    command = case.command if case.command in SUBCOMMANDS else None
    if code == 1 or "internal error" in stderr or "Traceback" in stderr:
        problems.append(f"internal error: {stderr.strip()[:300]}")
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        problems.append(f"exception escaped: {type(result.exception).__name__}: "
                        f"{result.exception}")
    if command and code not in documented(command) | {0}:
        problems.append(f"exit {code} is not among {command}'s documented codes")
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    if code not in (0,) and "--help" not in case.args:
        errors = [ln for ln in lines if ln.startswith(("lesample: error: ", "lesample: stopped: "))]
        if len(errors) != 1 or (len(lines) != 1 and code not in (12, 13, 14)):
            problems.append(f"exit {code} without exactly one line: {stderr[:300]!r}")
        elif code in (30, 31) and not _names_a_file(errors[0], d, out, case):
            problems.append(f"a file error that names no file: {errors[0]}")
    for name, data in before.items():
        if after.get(name) != data and not _is_output(name, d, out, case, code):
            problems.append(f"input {name} was changed or removed")
    new = set(after) - set(before)
    leftovers = [n for n in new if n.endswith(".tmp") or "/." in f"/{n}"]
    if leftovers:
        problems.append(f"temporary files left: {leftovers}")
    if code not in (0, 12, 13, 14) and new - {"r.jsonl.torn"}:
        problems.append(f"a failed command left files: {sorted(new)}")
    return problems


def _names_a_file(line: str, d: Path, out: str, case: Case) -> bool:
    if any(s in line for s in (str(d), "<stdin>", "<stdout>", "''", "/proc/", "s9", "nope")):
        return True
    if out == "-" and line.startswith("lesample: error: -: "):
        return True
    parts = line.split(": ")  # lesample: error: WHAT: message
    named = parts[2] if len(parts) > 3 else ""
    return any(a in line for a in case.args if a and not a.startswith("-")) or any(
        a == named for a in case.args if a)  # an output file called "--seed" is a file too


def _is_output(name: str, d: Path, out: str, case: Case, code: int) -> bool:
    """Is ``name`` (relative to ``d``) a file the command may write?"""
    if code not in (0, 12, 13, 14) and case.command != "bench":
        return False
    path = str(d / name)
    outputs = {out, os.path.realpath(out)} if out else set()
    outputs |= {a.replace("{d}", str(d)) for a in case.args if a.startswith("{d}/")
                and a.endswith((".yaml", ".json", ".jsonl", ".torn"))} if case.command in (
        "execute", "bench") else set()
    if case.command == "bench":
        outputs.add(str(d / "r.jsonl"))
    if case.command in ("report", "capture") and out:
        return path.startswith(out) or path.startswith(os.path.realpath(out))
    return path in outputs or os.path.realpath(path) in outputs

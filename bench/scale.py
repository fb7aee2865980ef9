"""Planning at scale (issue 8): where a plan call's time goes, the candidate searches, and every
method's episodes on generated scenes of 8 to 50 items, in the symbolic world.

For N = 8, 12, 16, 20, 30, 50 items (9 heavy, or N/2 below 18 items; a 3 x 3 box, or as many
slots as heavy items; stacks up to 3 high), ``--scenes`` seeded scenes each:

1. one plan call taken apart (the initial state, the true classes): writing the SAS+ task,
   starting a process, FD's reading of the task, its search; against FD's own translator and
   the fast-downward.py driver;
2. the candidate searches on the same tasks: time and plan length against the lower bound;
3. every method's episodes (H = ``--entropy``): median and p90 of a plan call (of a decision,
   for the methods that plan without Fast Downward), the episode's planning time and wall
   time, items packed, success, and plan lengths against the lower bound;
4. the growth exponent b of a fit  median plan call ~ a N^b.

Run:  python bench/scale.py [--sizes 8,12,16,20,30,50] [--scenes 3] [-o results/scale]
It writes OUTPUT/scale.json (every number) and OUTPUT/report.md (the tables).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from lesample import fd_wrapper
from lesample.core.catalogue import default_catalogue
from lesample.core.generate import SceneSpec, generate
from lesample.core.scene import dump_scene
from lesample.domains import grocery
from lesample.domains.grocery import plan_length_bound, problem_pddl, sas
from lesample.errors import LesampleError
from lesample.fd_wrapper import inprocess, process
from lesample.loop import runner
from lesample.loop.planning import TaskPlanner
from lesample.loop.runner import EpisodeConfig, run_episode
from lesample.methods import METHODS

SEARCHES = {
    "lazy greedy FF (default)": fd_wrapper.DEFAULT_SEARCH,
    "lama-first": "let(hlm,landmark_sum(lm_factory=lm_reasonable_orders_hps(lm_rhw()),pref=false),"
                  "let(hff,ff(),lazy_greedy([hff,hlm],preferred=[hff,hlm],reopen_closed=false)))",
    "eager greedy FF": "let(h,ff(),eager_greedy([h],preferred=[h]))",
    "A* LM-cut (optimal)": fd_wrapper.planner.OPTIMAL_SEARCH,
}
OPTIMAL_UP_TO = 30  # A*(LM-cut) is tried up to this many items, with OPTIMAL_LIMIT seconds
OPTIMAL_LIMIT = 20.0
TRANSLATED_UP_TO = 12  # and on FD's translation of the PDDL problem up to this many
TIMEOUT = 3600.0  # episode seconds: 50 items take 100 actions of 10 nominal seconds each


def spec(items: int, seed: int) -> SceneSpec:
    heavy = 9 if items >= 18 else items // 2
    side = 3 if heavy == 9 else None
    grid = (side, side) if side else (1, heavy)
    return SceneSpec(items, heavy, grid, 3, seed)


def scenes(sizes, count, out: Path) -> dict[int, list]:
    catalogue = default_catalogue()
    made = {}
    for n in sizes:
        made[n] = []
        for seed in range(count):
            scene = generate(spec(n, 100 * n + seed), catalogue)
            path = out / "scenes" / f"s{n}-{seed}.yaml"
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(dump_scene(scene))
            made[n].append((scene, str(path)))
    return made


def pct(values, q):
    return float(np.percentile(values, q)) if values else None


def med(values):
    return statistics.median(values) if values else None


# 1. one plan call, taken apart

def fd_times(output: str) -> tuple[float | None, float | None]:
    """FD's own 'Total time' (reading the task, setting up, searching) and 'Search time'."""
    total = re.search(r"Total time: ([0-9.]+)s", output)
    search = re.search(r"Search time: ([0-9.]+)s", output)
    return (float(total.group(1)) if total else None, float(search.group(1)) if search else None)


def downward(task: str, search: str, limit: float | None = 60.0) -> dict:
    argv = [str(inprocess._bin_dir() / "downward"), "--search", search,
            "--internal-plan-file", "/dev/null"]
    start = time.perf_counter()
    done = process.run(argv, time_limit=limit, stdin=task)
    wall = time.perf_counter() - start
    total, search_time = fd_times(done.stdout)
    length = re.search(r"Plan length: (\d+)", done.stdout)
    return {"wall": wall, "fd_total": total, "fd_search": search_time,
            "length": int(length.group(1)) if length else None, "timed_out": done.timed_out}


def breakdown(scene, tmp: Path, repeats: int = 5) -> dict:
    """One call's parts, each the median of ``repeats``."""
    catalogue = default_catalogue()
    graph, classes = scene.graph, scene.classes
    heavy = {o: catalogue.is_heavy(c) for o, c in classes.items()}
    rows: dict[str, list[float]] = {k: [] for k in (
        "write", "spawn", "downward", "fd_total", "fd_search", "translate", "driver", "loop")}
    load = open("/proc/loadavg").read().split()[0]
    problem = tmp / "p.pddl"
    problem.write_text(problem_pddl(graph, classes, catalogue.heavy_classes))
    planner = TaskPlanner(catalogue=catalogue)
    for k in range(repeats):
        start = time.perf_counter()
        task = sas.sas_task(graph, heavy)
        rows["write"].append(time.perf_counter() - start)
        start = time.perf_counter()
        process.run(["/bin/true"])
        rows["spawn"].append(time.perf_counter() - start)
        run = downward(task, fd_wrapper.DEFAULT_SEARCH)
        rows["downward"].append(run["wall"])
        rows["fd_total"].append(run["fd_total"])
        rows["fd_search"].append(run["fd_search"])
        start = time.perf_counter()
        inprocess.translate(grocery.DOMAIN_PDDL, problem)
        rows["translate"].append(time.perf_counter() - start)
        start = time.perf_counter()
        planner.solve(graph, classes)
        rows["loop"].append(time.perf_counter() - start)
        if k < 2 or len(graph.objects) <= 20:
            start = time.perf_counter()
            fd_wrapper.plan(grocery.DOMAIN_PDDL, problem, time_limit=120)
            rows["driver"].append(time.perf_counter() - start)
    planner.close()
    return {**{k: med(v) for k, v in rows.items()}, "loop_min": min(rows["loop"]),
            "downward_min": min(rows["downward"]), "spawn_min": min(rows["spawn"]),
            "load": float(load)}


# 2. the candidate searches

def candidates(scene, tmp: Path) -> dict:
    catalogue = default_catalogue()
    heavy = {o: catalogue.is_heavy(c) for o, c in scene.classes.items()}
    task = sas.sas_task(scene.graph, heavy)
    bound = plan_length_bound(scene.graph, heavy)
    out = {"bound": bound}
    for name, search in SEARCHES.items():
        optimal = search == fd_wrapper.planner.OPTIMAL_SEARCH
        if optimal and len(scene.items) > OPTIMAL_UP_TO:
            continue
        runs = [downward(task, search, OPTIMAL_LIMIT if optimal else 60.0) for _ in range(3)]
        out[name] = {**runs[0], "wall": med([r["wall"] for r in runs]),
                     "fd_total": med([r["fd_total"] for r in runs if r["fd_total"]])}
    if len(scene.items) <= TRANSLATED_UP_TO:
        problem = tmp / "p.pddl"
        problem.write_text(problem_pddl(scene.graph, scene.classes, catalogue.heavy_classes))
        translated = inprocess.translate(grocery.DOMAIN_PDDL, problem)
        out[TRANSLATED] = downward(translated, fd_wrapper.planner.OPTIMAL_SEARCH, OPTIMAL_LIMIT)
    return out


TRANSLATED = "A* LM-cut on FD's translation"


# 3. episodes

class RecordingPlanner(TaskPlanner):
    """The loop's planner, also keeping each plan's length and the lower bound for its state."""
    calls_seen: list[tuple[int, int]] = []

    def solve(self, graph, hypothesis):
        actions = super().solve(graph, hypothesis)
        heavy = {o: c in self.catalogue.heavy_classes for o, c in hypothesis.items()}
        RecordingPlanner.calls_seen.append((len(actions), plan_length_bound(graph, heavy)))
        return actions


def episodes(path: str, method: str, entropy: float, runs: int) -> list[dict]:
    runner.TaskPlanner = RecordingPlanner
    out = []
    for seed in range(runs):
        RecordingPlanner.calls_seen = []
        start = time.perf_counter()
        try:
            r = run_episode(EpisodeConfig(path, entropy, method=method, seed=seed,
                                          timeout=TIMEOUT)).result
        except LesampleError as err:
            out.append({"error": str(err)})
            continue
        out.append({"success": r["success"], "items_packed": r["items_packed"],
                    "items_total": r["items_total"], "actions": r["actions"],
                    "mistakes": r["mistakes"], "decisions": r["decisions"],
                    "plan_calls": r["plan_calls"], "plan_call_times": r["plan_call_times"],
                    "plan_call_cpu": r["plan_call_cpu"],
                    "planning_time": r["planning_time"], "wall_time": r["wall_time"],
                    "process_wall": time.perf_counter() - start,
                    "failed_decisions": r["failed_decisions"],
                    "lengths": list(RecordingPlanner.calls_seen)})
    runner.TaskPlanner = TaskPlanner
    return out


def summarise(runs: list[dict]) -> dict:
    ok = [r for r in runs if "error" not in r]
    calls = [t for r in ok for t in r["plan_call_times"]]
    cpu = [t for r in ok for t in r["plan_call_cpu"]]
    decisions = [r["planning_time"] / r["decisions"] for r in ok if r["decisions"]]
    excess = [n - b for r in ok for n, b in r["lengths"]]
    return {"episodes": len(runs), "errors": len(runs) - len(ok),
            "success": sum(r["success"] for r in ok),
            "items_packed": med([r["items_packed"] for r in ok]),
            "call_median": med(calls), "call_p90": pct(calls, 90), "calls": len(calls),
            "call_cpu_median": med(cpu),
            "decision_median": med(decisions),
            "planning_time": med([r["planning_time"] for r in ok]),
            "wall_time": med([r["wall_time"] for r in ok]),
            "plans_at_bound": sum(e == 0 for e in excess), "plans": len(excess),
            "excess_max": max(excess) if excess else None}


def exponent(points: list[tuple[int, float]]) -> float | None:
    """b of the least-squares fit log t = log a + b log N."""
    points = [(n, t) for n, t in points if t]
    if len(points) < 2:
        return None
    x = np.log([n for n, _ in points])
    y = np.log([t for _, t in points])
    return float(np.polyfit(x, y, 1)[0])


# the report

def ms(value) -> str:
    return "-" if value is None else f"{1000 * value:.1f}"


def report(data: dict) -> str:
    lines = ["# Planning at scale: measured", "", f"`{data['command']}`", "",
             f"Machine: {data['machine']}", "", "## One plan call, taken apart (ms, median)", "",
             "Median of 5 (min in brackets); the initial state with the true classes. *process "
             "start*: `/bin/true` through `fd_wrapper.process.run`; *downward wall*: the search "
             "binary from start to exit; *TaskPlanner.solve*: what a method's plan call costs "
             "(write, search, read the plan back); the last two columns are what a call cost "
             "before (the translator alone, in process; the driver: a new Python, the "
             "translator and the search).", "",
             "| items | load avg | write SAS+ | process start | FD reads + sets up | FD search | "
             "downward wall | TaskPlanner.solve | FD translator alone | fast-downward.py |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for n, b in data["breakdown"].items():
        setup = None if b["fd_total"] is None else b["fd_total"] - b["fd_search"]
        lines.append(f"| {n} | {b['load']:.1f} | {ms(b['write'])} | {ms(b['spawn'])} "
                     f"({ms(b['spawn_min'])}) | {ms(setup)} | {ms(b['fd_search'])} | "
                     f"{ms(b['downward'])} ({ms(b['downward_min'])}) | {ms(b['loop'])} "
                     f"({ms(b['loop_min'])}) | {ms(b['translate'])} | {ms(b['driver'])} |")
    lines += ["", "## Candidate searches on the direct SAS+ task (median over scenes)", "",
              "Each search 3 times per scene; *wall*: the search binary from start to exit; "
              "*FD total*: its own 'Total time' (reading the task, setting up, landmarks, "
              "search), which the machine's load inflates less.", "",
              "| items | search | downward wall, ms | FD total, ms | plan length | lower bound |",
              "|---|---|---|---|---|---|"]
    for n, rows in data["candidates"].items():
        for name in [*SEARCHES, TRANSLATED]:
            runs = [r[name] for r in rows if name in r]
            if not runs:
                continue
            done = [r for r in runs if not r["timed_out"]]
            wall = med([r["wall"] for r in done])
            total = med([r["fd_total"] for r in done if r["fd_total"]])
            lengths = "/".join(str(r["length"]) if not r["timed_out"] else "timeout" for r in runs)
            lines.append(f"| {n} | {name} | {ms(wall) if done else f'> {OPTIMAL_LIMIT:g} s'} "
                         f"| {ms(total)} | {lengths} | {'/'.join(str(r['bound']) for r in rows)} |")
    lines += ["", f"## Episodes (H = {data['entropy']}, {data['runs']} seeds x "
              f"{data['scenes']} scenes per size, timeout {TIMEOUT:g} s)", "",
              "*plan call*: wall ms of a method's call to Fast Downward (median / p90 over every "
              "call of the episodes), and the CPU ms it used, this process's and the search "
              "binary's (median): what the call costs when the machine is not shared; "
              "*decision*: a method's whole decision (for POMCP-ER and DESPOT, their tree "
              "search, without Fast Downward).", "",
              "| items | method | success | items packed | plan call median / p90, ms | "
              "plan call CPU, ms | decision median, ms | planning / episode, s | "
              "wall / episode, s | plans at the bound |", "|---|---|---|---|---|---|---|---|---|---|"]
    for n, by_method in data["episodes"].items():
        for m, s in by_method.items():
            lines.append(f"| {n} | {m} | {s['success']}/{s['episodes']} | {s['items_packed']} | "
                         f"{ms(s['call_median'])} / {ms(s['call_p90'])} | "
                         f"{ms(s['call_cpu_median'])} | {ms(s['decision_median'])} | {s['planning_time']:.2f} | "
                         f"{s['wall_time']:.2f} | {s['plans_at_bound']}/{s['plans']} |")
    lines += ["", "## Growth of a plan call in N (fit t ~ a N^b)", "",
              "| method | b, median plan call | b, median decision |", "|---|---|---|"]
    for m, (b_call, b_decision) in data["exponents"].items():
        lines.append(f"| {m} | {'-' if b_call is None else f'{b_call:.2f}'} | "
                     f"{'-' if b_decision is None else f'{b_decision:.2f}'} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    from lesample.cli import count

    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", default="8,12,16,20,30,50")
    parser.add_argument("--scenes", type=count(1), default=3)
    parser.add_argument("--runs", type=count(1), default=2, help="seeds per scene and method")
    parser.add_argument("--entropy", type=float, default=0.3)
    parser.add_argument("--methods", default=",".join(METHODS))
    parser.add_argument("-o", "--output", default="results/scale")
    args = parser.parse_args()
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    sizes = [int(n) for n in args.sizes.split(",")]
    made = scenes(sizes, args.scenes, out)
    data = {"command": "python bench/scale.py " + " ".join(sys.argv[1:]),
            "machine": machine(), "entropy": args.entropy, "runs": args.runs,
            "scenes": args.scenes, "breakdown": {}, "candidates": {}, "episodes": {}}
    scratch = Path(tempfile.mkdtemp(prefix="lesample-scale-"))
    for n in sizes:
        log(f"{n} items: one call, the candidate searches")
        data["breakdown"][n] = breakdown(made[n][0][0], scratch)
        data["candidates"][n] = [candidates(scene, scratch) for scene, _ in made[n]]
        data["episodes"][n] = {}
        for m in args.methods.split(","):
            log(f"{n} items: {m} episodes")
            runs = [r for _, path in made[n] for r in episodes(path, m, args.entropy, args.runs)]
            data["episodes"][n][m] = summarise(runs)
    data["exponents"] = {m: (exponent([(n, data["episodes"][n][m]["call_median"]) for n in sizes]),
                             exponent([(n, data["episodes"][n][m]["decision_median"])
                                       for n in sizes]))
                         for m in args.methods.split(",")}
    shutil.rmtree(scratch, ignore_errors=True)
    (out / "scale.json").write_text(json.dumps(data, indent=1) + "\n")
    (out / "report.md").write_text(report(data))
    print(report(data))


def machine() -> str:
    import os
    import platform

    return (f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
            f"Python {platform.python_version()}; load average at start "
            f"{open('/proc/loadavg').read().split()[0]}")


def log(text: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {text}", file=sys.stderr, flush=True)


if __name__ == "__main__":
    from lesample.cli import script

    script(main)

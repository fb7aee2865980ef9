"""What ``lesample loop`` shows while it runs: a rich live view on a terminal (the current
plan, the belief with per-object entropy, the mistakes so far), plain lines otherwise."""

from __future__ import annotations

from typing import Any

from rich.console import Console, Group
from rich.live import Live
from rich.table import Table

from lesample.core.belief import Belief


def belief_table(belief: Belief, hypothesis: dict[str, str] | None = None) -> Table:
    table = Table(title=f"belief  H = {belief.entropy:.3f}", expand=False)
    for column in ("object", "support", "top class", "p", "H_i", "planned as", "seen"):
        table.add_column(column)
    entropies = belief.object_entropy()
    for obj in belief.objects:
        top = belief.top(obj.id)
        planned = (hypothesis or {}).get(obj.id, "")
        table.add_row(obj.id, belief.graph.support[obj.id], top, f"{max(obj.probs):.2f}",
                      f"{entropies[obj.id]:.2f}", planned if planned != top else f"[dim]{planned}",
                      "yes" if obj.observed else "")
    return table


class LoopView:
    """An ``on_event`` callback for an Episode."""

    def __init__(self, console: Console, title: str):
        self.console, self.title = console, title
        self.live = Live(console=console, refresh_per_second=8, transient=False) \
            if console.is_terminal else None
        self.plan: list[str] = []
        self.done = 0
        self.mistakes = 0
        self.hypothesis: dict[str, str] | None = None
        self.log: list[str] = []

    def __enter__(self) -> "LoopView":
        if self.live:
            self.live.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        if self.live:
            self.live.__exit__(*exc)

    def __call__(self, kind: str, data: dict[str, Any]) -> None:
        line = self._line(kind, data)
        if self.live is None:
            if line:
                self.console.print(line, highlight=False)
            return
        if line:
            self.log = (self.log + [line])[-6:]
        self.live.update(self._render(data.get("belief")))

    def _line(self, kind: str, data: dict[str, Any]) -> str | None:
        if kind == "plan":
            decision = data["decision"]
            self.plan, self.done, self.hypothesis = [str(a) for a in decision.actions], 0, \
                decision.hypothesis
            return f"plan: {len(self.plan)} actions for a sampled hypothesis"
        if kind == "action":
            self.done += 1
            obs = data["observation"]
            if not data["valid"]:
                self.mistakes += 1
                return (f"{data['action']}: saw {obs.picked_class}, expected "
                        f"{self.hypothesis.get(data['action'].obj)}: mistake {self.mistakes}, "
                        "replanning")
            return f"{data['action']}" + (f"  (saw {obs.picked_class})" if obs.picked_class else "")
        if kind == "failure":
            return f"{data['action']}: failed ({data['observation'].failure}), replanning"
        if kind == "timeout":
            return f"decision failed: {data['error']}"
        if kind == "joined":
            return f"newly visible: {', '.join(data['objects'])}"
        return None

    def _render(self, belief: Belief | None):
        plan = Table(title=f"{self.title}  mistakes {self.mistakes}", show_header=False)
        plan.add_column("step")
        for k, step in enumerate(self.plan):
            plan.add_row(f"[green]✓ {step}" if k < self.done else f"  {step}")
        parts = [plan]
        if belief is not None:
            parts.append(belief_table(belief, self.hypothesis))
        parts += self.log
        return Group(*parts)


def summary_table(record: dict[str, Any]) -> Table:
    r = record["result"]
    table = Table(title=f"{record['method']} on {record['scene']}  H = {record['entropy']}  "
                        f"seed {record['seed']}")
    table.add_column("metric")
    table.add_column("value", justify="right")
    rows = [("success", "yes" if r["success"] else "no"),
            ("items packed", f"{r['items_packed']} / {r['items_total']}"),
            ("mistakes (Validate false)", r["mistakes"]), ("actions", r["actions"]),
            ("failed actions", r["failed_actions"]), ("plan calls", r["plan_calls"]),
            ("failed decisions (out of time)", r.get("failed_decisions", 0)),
            ("planning time (s)", f"{r['planning_time']:.3f}"),
            ("motion planning (s)", f"{r['motion_time']:.3f}"),
            ("robot time (s, simulated)", f"{r['robot_time']:.1f}"),
            ("episode time (s)", f"{r['episode_time']:.1f}"),
            ("time per action (s)", f"{r['time_per_action']:.2f}"),
            ("wall time (s)", f"{r['wall_time']:.2f}"), ("stopped", r["stop_reason"])]
    for name, value in rows:
        table.add_row(name, str(value))
    if r["arrangement_errors"]:
        table.add_row("arrangement errors", "; ".join(r["arrangement_errors"]))
    return table

"""What ``lesample loop`` shows while it runs: on a terminal a log of events that stays in the
scrollback, under it a live region (the current plan, the belief with per-object entropy, the
mistakes so far); plain lines otherwise."""

from __future__ import annotations

from typing import Any

from rich import box
from rich.console import Console, Group
from rich.live import Live
from rich.table import Table
from rich.text import Text

from lesample.core.belief import Belief
from lesample.loop.record import RunRecord


MAX_BELIEF_ROWS = 10  # with the plan window and the title: within an 80 x 24 terminal
PLAN_WINDOW = 5  # steps of the current plan shown around the next one


def belief_table(belief: Belief, hypothesis: dict[str, str] | None = None,
                 max_rows: int = MAX_BELIEF_ROWS) -> Table:
    table = Table(title=f"belief  H = {belief.entropy:.3f}", box=box.SIMPLE_HEAD,
                  padding=(0, 1), expand=False, title_justify="left")
    for column in ("object", "on", "top class", "p", "H_i", "planned as", "seen"):
        table.add_column(column, no_wrap=True, overflow="ellipsis", max_width=16)
    entropies = belief.object_entropy()
    for obj in belief.objects[:max_rows]:
        top = belief.top(obj.id)
        planned = (hypothesis or {}).get(obj.id, "")
        table.add_row(obj.id, belief.graph.support[obj.id], top, f"{max(obj.probs):.2f}",
                      f"{entropies[obj.id]:.2f}",
                      Text(planned, style="" if planned != top else "dim"),
                      "yes" if obj.observed else "")
    if len(belief.objects) > max_rows:
        table.add_row(f"... {len(belief.objects) - max_rows} more", "", "", "", "", "", "")
    return table


class LoopView:
    """An ``on_event`` callback for an Episode. On a terminal every event is printed as a
    line that stays in the scrollback, above a live region (the title with the mistakes so
    far, a window of the current plan, the belief) that fits 80 x 24; otherwise plain lines."""

    def __init__(self, console: Console, title: str):
        self.console, self.title = console, title
        self.live = Live(console=console, refresh_per_second=8, transient=True,
                         vertical_overflow="crop") if console.is_terminal else None
        self.plan: list[str] = []
        self.done = 0
        self.mistakes = 0
        self.hypothesis: dict[str, str] | None = None
        self.belief: Belief | None = None
        self.status = "starting: loading the world"

    def __enter__(self) -> "LoopView":
        if self.live:
            self.live.update(self._render(), refresh=True)
            self.live.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        if self.live:
            self.live.__exit__(*exc)

    def __call__(self, kind: str, data: dict[str, Any]) -> None:
        line = self._line(kind, data)
        if line:  # above the live region: it scrolls, and stays
            self.console.print(line, highlight=False, markup=False)
        if self.live is not None:
            self.belief = data.get("belief") or self.belief
            self.live.update(self._render())

    def _line(self, kind: str, data: dict[str, Any]) -> str | None:
        if kind == "belief":
            belief = data["belief"]
            self.status = "planning"
            return f"perceived {len(belief.objects)} objects, H = {belief.entropy:.3f}"
        if kind == "plan":
            decision = data["decision"]
            self.plan, self.done, self.hypothesis = [str(a) for a in decision.actions], 0, \
                decision.hypothesis
            self.status = "executing"
            return f"plan: {len(self.plan)} actions for a sampled hypothesis"
        if kind == "action":
            self.done += 1
            obs = data["observation"]
            if not data["valid"]:
                self.mistakes += 1
                self.status = "replanning"
                return (f"  {data['action']}: saw {obs.picked_class}, expected "
                        f"{self.hypothesis.get(data['action'].obj)}: mistake {self.mistakes}, "
                        "replanning")
            seen = f"  (saw {obs.picked_class})" if obs.picked_class else ""
            return f"  {data['action']}{seen}"
        if kind == "failure":
            self.status = "replanning"
            return f"  {data['action']}: failed ({data['observation'].failure}), replanning"
        if kind == "timeout":
            self.status = "replanning"
            return f"  decision failed: {data['error']}"
        if kind == "joined":
            return f"newly visible: {', '.join(data['objects'])}"
        if kind == "done":
            self.status = "done"
        return None

    def _render(self):
        head = Text(f"{self.title}  mistakes {self.mistakes}  [{self.status}]", style="bold")
        parts: list[Any] = [head]
        if self.plan:
            start = max(0, min(self.done - 1, len(self.plan) - PLAN_WINDOW))
            shown = self.plan[start:start + PLAN_WINDOW]
            marks = ["✓" if start + k < self.done else "›" if start + k == self.done else " "
                     for k in range(len(shown))]
            lines = [f"{mark} {start + k + 1:>2}. {step}"
                     for k, (mark, step) in enumerate(zip(marks, shown))]
            parts.append(Text(f"plan ({self.done}/{len(self.plan)} done)\n" + "\n".join(lines)))
        if self.belief is not None:
            parts.append(belief_table(self.belief, self.hypothesis))
        return Group(*parts)


def summary_table(record: RunRecord) -> Table:
    r = record.result
    table = Table(title=f"{record.method} on {record.scene}  H = {record.entropy}  "
                        f"seed {record.seed}")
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

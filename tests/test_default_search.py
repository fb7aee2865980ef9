"""The default search (lazy greedy FF) gives the optimal action count on the shipped 8-item
scenes for every hypothesis the loop draws: each plan call of real episodes is solved again
with A* and LM-cut, through FD's own translator, and the lengths compared."""

from __future__ import annotations

import pytest

from lesample import fd_wrapper
from lesample.core.scene import SHIPPED
from lesample.loop import runner
from lesample.loop.planning import PlannerOptions, TaskPlanner
from lesample.loop.runner import EpisodeConfig, run_episode


class CheckedPlanner(TaskPlanner):
    """The loop's planner, each of whose plans is compared with an optimal one."""
    pairs: list[tuple[int, int]] = []

    def solve(self, graph, hypothesis):
        actions = super().solve(graph, hypothesis)
        optimal = TaskPlanner(PlannerOptions(search=fd_wrapper.planner.OPTIMAL_SEARCH,
                                             translator="fd"), self.catalogue)
        try:
            CheckedPlanner.pairs.append((len(actions), len(optimal.solve(graph, hypothesis))))
        finally:
            optimal.close()
        return actions


@pytest.fixture
def checked(monkeypatch):
    monkeypatch.setattr(runner, "TaskPlanner", CheckedPlanner)
    CheckedPlanner.pairs = []
    return CheckedPlanner.pairs


def test_the_default_search_is_the_default():
    assert fd_wrapper.DEFAULT_SEARCH == "let(h,ff(),lazy_greedy([h],preferred=[h]))"
    assert TaskPlanner().direct


@pytest.mark.parametrize("method, seeds, entropies", [
    ("lesample", 2, (0.1, 0.3, 0.5, 0.7, 0.9)),
    ("ffreplan", 2, (0.1, 0.3, 0.5, 0.7, 0.9)),
    ("bpstream", 1, (0.5,)),
])
def test_default_plans_are_as_short_as_optimal_on_the_shipped_scenes(checked, method, seeds,
                                                                       entropies):
    for scene in SHIPPED:
        for entropy in entropies:
            for seed in range(seeds):
                result = run_episode(EpisodeConfig(scene, entropy, method=method,
                                                   seed=seed)).result
                assert result["success"], (scene, entropy, seed)
    assert len(checked) >= 5 * len(entropies) * seeds
    assert [p for p in checked if p[0] != p[1]] == []

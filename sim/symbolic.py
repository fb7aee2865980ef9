"""A symbolic simulator: the true scene graph, updated by the grocery actions' semantics.

Fast and exact: an action succeeds when its preconditions hold in the true world (with the
true weights), and takes a nominal robot time. The observation after a pick is the true class
of the picked object, as the paper's Validate assumes.
"""

from __future__ import annotations

from dataclasses import replace

from lesample.core.catalogue import Catalogue, default_catalogue
from lesample.domains.grocery import Action, apply, arrangement_errors, violation
from lesample.core.scene import Scene
from lesample.core.scenegraph import SceneGraph
from lesample.loop.world import Observation

# Nominal seconds per pick or place on the symbolic robot: the paper's measured average time
# per action for LESAMPLE (Table I, 11.5 s) includes its planning; this is the motion alone.
NOMINAL_ACTION_TIME = 10.0


class SymbolicWorld:
    name = "symbolic"

    def __init__(self, scene: Scene, catalogue: Catalogue | None = None,
                 action_time: float = NOMINAL_ACTION_TIME):
        self.catalogue = catalogue or default_catalogue()
        self.initial = scene
        self.graph: SceneGraph = scene.graph
        self.classes = scene.classes
        self.heavy = {o: self.catalogue.is_heavy(c) for o, c in self.classes.items()}
        self.action_time = action_time

    def execute(self, action: Action) -> Observation:
        why = violation(self.graph, action, self.heavy)
        if why is not None:  # the robot tried: a failed attempt costs the time of an action
            return Observation(str(action), False, failure=why, robot_time=self.action_time,
                               graph=self.graph)
        self.graph = apply(self.graph, action)
        seen = self.classes[action.obj] if action.is_pick else None
        return Observation(str(action), True, picked_class=seen, robot_time=self.action_time,
                           graph=self.graph)

    def scene(self) -> Scene:
        items = []
        for item in self.initial.items:
            support = self.graph.support[item.id]
            moved = support != item.on or self.graph.slot.get(item.id) != item.slot
            items.append(replace(item, on=support, slot=self.graph.slot.get(item.id),
                                 xy=item.xy if support == "table" else None,
                                 pose=None) if moved else item)
        return replace(self.initial, items=tuple(items))

    def judge(self) -> list[str]:
        return arrangement_errors(self.graph, self.heavy)

    def close(self) -> None:
        pass




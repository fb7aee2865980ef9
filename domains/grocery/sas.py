"""The grocery task written directly as a SAS+ task for Fast Downward's search, and its plans
read back as grocery actions.

Why: a replan changes only the initial state, yet FD's translator (parse, normalise, ground,
find invariants) costs 30 ms at 8 items and 0.6-0.9 s at 50, ten times the search
(docs/scale.md). This domain is known, so its SAS+ task can be written in a few ms.

The encoding is ``domain.pddl``'s semantics with one abstraction that keeps plan lengths:
the box is a set of floor-slot stacks, and a light item is packed onto a *stack* (``pack-light
x @s``), not onto a named item, because every clear packed item is an equally good base. The
plan names the item: ``plan`` replays the actions and fills in the top of stack s. What the
abstraction gives up is taking an item out of the box after the plan put it there, which an
optimal plan never needs (putting it down instead costs the same); items already in the box
when the plan starts can be taken out (to free a slot for a heavy item). A* with LM-cut on this
task and on FD's translation of ``problem_pddl`` agree on the optimal cost
(tests/test_grocery_sas.py checks it on random states and hypotheses).

Variables: per item its place (table, hand, packed by the plan, or where it started, when on
an item or in a slot), whether it is packed (the goal), and, for an item under another on the
table, whether it is clear; per slot the top of its stack (free, one of the items it started
with, or something the plan packed) and whether it is occupied; the hand. Operators: about
4N + N_light x S + N_heavy x S, against ~2 N_light x N for the ground PDDL (600 against 4300
at 50 items, 9 slots).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Mapping

from lesample.core.scenegraph import BOX, HAND, TABLE, SceneGraph
from lesample.domains.grocery.semantics import Action, apply, slot_name

TABLE_V, HAND_V, PACKED_V, START_V = 0, 1, 2, 3  # values of an item's place
# How many light items a slot's stack carries, counted up to LAYERS - 1 ("that many or more").
# It never forbids a pack (each stack takes a pack-light at every count); it orders them:
# Fast Downward's greedy search breaks ties between equally good successors by operator order,
# and with one ``pack-light x @s`` per slot it put every light item on slot 1's stack, a
# tower of 11 at 20 items that the physical tote (15 cm deep) cannot hold. Listing the packs
# onto the least loaded stacks first, and the heavy items' operators before the light ones'
# (so that the floor fills before the light items need it), spreads the light items over the
# heavy ones, as the paper's authors' box does (light on heavy, then light on light:
# AUTHORS.md).
LAYERS = 3
YES, NO = 0, 1
FREE, EXT = 0, 1  # values of a slot's top: free, a plan-packed item; 2 + k: its k-th item
EMPTY, FULL = 0, 1


def stacks(graph: SceneGraph) -> dict[int, list[str]]:
    """Each occupied slot's stack, bottom to top."""
    out = {}
    for obj, slot in graph.slot.items():
        chain = [obj]
        while (above := graph.above(chain[-1])) is not None:
            chain.append(above)
        out[slot] = chain
    return out


def stack_top(graph: SceneGraph, slot: int) -> str | None:
    """The clear item on top of the stack in ``slot``, None when the slot is free."""
    obj = next((o for o, s in graph.slot.items() if s == slot), None)
    while obj is not None and (above := graph.above(obj)) is not None:
        obj = above
    return obj


def operator_names(graph: SceneGraph, actions: Iterable[str]) -> set[str]:
    """The operators of ``sas_task(graph, ...)`` that carry out ground ``actions`` (as
    ``(pack-light o2 o3)``): a light item goes onto a stack, not an item, so packing it on
    ``o3`` is the operator onto the stack that ``o3`` now tops (none while it tops none; and
    left out, that operator is out for whatever else would top that stack in the plan)."""
    names = set()
    for action in actions:
        words = action.strip("() ").lower().split()
        if words[:1] == ["pack-light"] and len(words) == 3:
            names.update(f"pack-light {words[1]} @{s}" for s in stacks(graph)
                         if stack_top(graph, s) == words[2])
        else:
            names.add(" ".join(words))
    return names


@dataclass
class _Writer:
    graph: SceneGraph
    heavy: Mapping[str, bool]
    names: list[str] = field(default_factory=list)
    domains: list[list[str]] = field(default_factory=list)
    init: list[int] = field(default_factory=list)
    ops: list[str] = field(default_factory=list)

    def var(self, name: str, values: list[str], start: int) -> int:
        self.names.append(name)
        self.domains.append(values)
        self.init.append(start)
        return len(self.names) - 1

    def op(self, name: str, prevail: list[tuple[int, int]],
           effects: list[tuple[int, int, int]]) -> None:
        """An operator: prevail conditions (var, value), effects (var, pre or -1, post)."""
        self.ops.append(
            f"begin_operator\n{name}\n{len(prevail)}\n"
            + "".join(f"{v} {d}\n" for v, d in prevail)
            + f"{len(effects)}\n" + "".join(f"0 {v} {a} {b}\n" for v, a, b in effects)
            + "1\nend_operator\n")


def sas_task(graph: SceneGraph, heavy: Mapping[str, bool]) -> str:
    """The SAS+ task (FD's translator output format, version 3) of packing ``graph``'s items
    when each weighs as ``heavy`` says. Unit costs; no mutex groups, no axioms."""
    w = _Writer(graph, heavy)
    where = {o: s for s, chain in stacks(graph).items() for o in chain}
    objects = sorted(graph.objects, key=lambda o: not heavy[o])  # heavy first: see LAYERS
    place = {o: _place_var(w, o) for o in objects}
    packed = {o: w.var(f"packed-{o}", ["yes", "no"], YES if o in where else NO)
              for o in objects}
    clear = {o: w.var(f"clear-{o}", ["yes", "no"], NO) for o in objects
             if o not in where and not graph.is_clear(o)}
    chains = stacks(graph)
    top = {s: w.var(f"top-slot{s}", ["free", "packed"] + chains.get(s, []),
                    2 + len(chains[s]) - 1 if s in chains else FREE)
           for s in range(1, graph.box_slots + 1)}
    occupied = {s: w.var(f"occupied-slot{s}", ["no", "yes"], int(s in chains)) for s in top}
    layer = {s: w.var(f"layer-slot{s}", [f"{k}" for k in range(LAYERS)],
                      min(len(chains.get(s, [None])) - 1, LAYERS - 1)) for s in top}
    hand = w.var("hand", ["empty", "full"], FULL if graph.held is not None else EMPTY)
    for obj in objects:
        _item_operators(w, obj, place, packed, clear, top, occupied, layer, hand, where, chains)
    return _text(w, [packed[o] for o in objects])


def _place_var(w: _Writer, obj: str) -> int:
    below = w.graph.support[obj]
    values = ["table", "hand", "packed"] + ([] if below in (TABLE, HAND) else ["start"])
    return w.var(f"place-{obj}", values,
                 {TABLE: TABLE_V, HAND: HAND_V}.get(below, START_V))


def _item_operators(w: _Writer, x: str, place, packed, clear, top, occupied, layer, hand, where,
                    chains) -> None:
    px, below = place[x], w.graph.support[x]
    own_clear = [(clear[x], YES)] if x in clear else []
    w.op(f"pick {x}", own_clear, [(px, TABLE_V, HAND_V), (hand, EMPTY, FULL)])
    w.op(f"put-down {x}", [], [(px, HAND_V, TABLE_V), (hand, FULL, EMPTY)])
    take = [(px, START_V, HAND_V), (hand, EMPTY, FULL), (packed[x], -1, NO)]
    if x in where:  # in the box at the start: only from the top of its stack
        s = where[x]
        k = chains[s].index(x)
        if below == BOX:
            w.op(f"unpack {x} {slot_name(s)}", [],
                 take + [(top[s], 2 + k, FREE), (occupied[s], -1, 0)])
        else:
            w.op(f"unstack {x} {below}", [], take + [(top[s], 2 + k, 2 + k - 1)])
    elif below not in (TABLE, HAND):  # on another item on the table
        freed = [(clear[below], -1, YES)] if below in clear else []
        w.op(f"unstack {x} {below}", own_clear, take[:2] + freed)
    pack = [(px, HAND_V, PACKED_V), (hand, FULL, EMPTY), (packed[x], -1, YES)]
    if w.heavy[x]:
        for s in top:
            w.op(f"pack-heavy {x} {slot_name(s)}", [],
                 pack + [(top[s], FREE, EXT), (occupied[s], 0, 1)])
        return
    for k in range(LAYERS):  # lowest layer first: see LAYERS
        for s in top:
            count = [(layer[s], k, k + 1)] if k + 1 < LAYERS else []
            full = [] if count else [(layer[s], k)]
            w.op(f"pack-light {x} @{s}", [(occupied[s], 1)] + full,
                 pack + [(top[s], -1, EXT)] + count)


def _text(w: _Writer, goal: list[int]) -> str:
    parts = ["begin_version\n3\nend_version\nbegin_metric\n0\nend_metric\n", f"{len(w.names)}\n"]
    for name, values in zip(w.names, w.domains):
        parts.append(f"begin_variable\n{name}\n-1\n{len(values)}\n"
                     + "".join(f"Atom {name}({v})\n" for v in values) + "end_variable\n")
    parts.append("0\nbegin_state\n" + "".join(f"{v}\n" for v in w.init) + "end_state\n")
    parts.append(f"begin_goal\n{len(goal)}\n" + "".join(f"{v} {YES}\n" for v in goal)
                 + "end_goal\n")
    parts.append(f"{len(w.ops)}\n")
    parts += w.ops
    parts.append("0\n")
    return "".join(parts)


def plan(graph: SceneGraph, steps: Iterable[str]) -> list[Action]:
    """The grocery actions of a plan for ``sas_task(graph, ...)``: ``(pack-light x @s)``
    becomes ``(pack-light x y)``, y the top of slot s's stack when x is packed."""
    actions = []
    for step in steps:
        words = step.strip().strip("()").split()
        if words[0] == "pack-light" and words[-1].startswith("@"):
            base = stack_top(graph, int(words[-1][1:]))
            if base is None:
                raise ValueError(f"{step}: the stack is empty")
            words[-1] = base
        action = Action(words[0], tuple(words[1:]))
        graph = apply(graph, action)
        actions.append(action)
    return actions

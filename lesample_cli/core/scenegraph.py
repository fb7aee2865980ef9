"""The structure of a scene graph: what rests on what (Section V of the paper).

Classes are not here: a scene graph's structure is what perception infers deterministically
(supports, box slots, the item in hand); its classes are what the belief is uncertain about.
Each object rests on exactly one support: the table, the box floor (in a numbered slot),
another object, or the robot's hand.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Mapping

from lesample.errors import FormatError

TABLE = "table"
HAND = "hand"
BOX = "box"
PLACES = (TABLE, HAND, BOX)


@dataclass(frozen=True)
class SceneGraph:
    support: Mapping[str, str]  # object id -> TABLE | HAND | BOX | another object id
    slot: Mapping[str, int] = field(default_factory=dict)  # objects on the box floor -> 1..n
    box_slots: int = 0

    @property
    def objects(self) -> tuple[str, ...]:
        return tuple(self.support)

    @functools.cached_property
    def _above(self) -> dict[str, str]:
        """support -> the object resting on it (the first, if a malformed graph has more);
        computed once per graph, which never changes (``moved`` makes a new one)."""
        index: dict[str, str] = {}
        for obj, below in self.support.items():
            index.setdefault(below, obj)
        return index

    def above(self, obj: str) -> str | None:
        """The object resting directly on ``obj``, if any."""
        return self._above.get(obj)

    def is_clear(self, obj: str) -> bool:
        return self.above(obj) is None

    @property
    def held(self) -> str | None:
        return self._above.get(HAND)

    def is_packed(self, obj: str) -> bool:
        """In the box: on the box floor, or on a stack that stands on it."""
        memo = self._packed
        if obj in memo:
            return memo[obj]
        chain, seen, packed = [], set(), False
        while obj not in seen:
            if obj in memo:
                packed = memo[obj]
                break
            seen.add(obj)
            chain.append(obj)
            below = self.support[obj]
            if below in (BOX, TABLE, HAND):
                packed = below == BOX
                break
            obj = below
        for item in chain:  # a cycle (never in a checked graph) is not packed, as before
            memo[item] = packed
        return packed

    @functools.cached_property
    def _packed(self) -> dict[str, bool]:
        """is_packed's answers so far (a graph never changes)."""
        return {}

    def free_slots(self) -> list[int]:
        taken = set(self.slot.values())
        return [s for s in range(1, self.box_slots + 1) if s not in taken]

    def moved(self, obj: str, to: str, slot: int | None = None) -> "SceneGraph":
        support = dict(self.support)
        support[obj] = to
        slots = {o: s for o, s in self.slot.items() if o != obj}
        if to == BOX:
            slots[obj] = int(slot)  # type: ignore[arg-type]
        return SceneGraph(support, slots, self.box_slots)

    def check(self, source: str | None = None) -> None:
        """Raise FormatError unless the supports form a forest consistent with the box."""
        def fail(message: str) -> None:
            raise FormatError(message, source=source)

        if self.box_slots < 0:
            fail("box slots must be >= 0")
        for obj, below in self.support.items():
            if obj in PLACES:
                fail(f"object id {obj!r} is reserved for a place")
            if below == obj:
                fail(f"object {obj!r} rests on itself")
            if below not in PLACES and below not in self.support:
                fail(f"object {obj!r} rests on {below!r}, which does not exist")
        held = [o for o, s in self.support.items() if s == HAND]
        if len(held) > 1:
            fail(f"more than one object in hand: {', '.join(held)}")
        for below in set(self.support.values()) - set(PLACES):
            tops = [o for o, s in self.support.items() if s == below]
            if len(tops) > 1:
                fail(f"{', '.join(tops)} all rest on {below!r}; one object per support")
        for obj in self.support:
            self._check_acyclic(obj, fail)
        self._check_slots(fail)

    def _check_acyclic(self, obj: str, fail) -> None:
        chain = [obj]
        while self.support[chain[-1]] not in PLACES:
            nxt = self.support[chain[-1]]
            if nxt in chain:
                fail(f"support cycle: {' -> '.join(chain + [nxt])}")
            chain.append(nxt)
        if self.support[chain[-1]] == HAND and len(chain) > 1:
            fail(f"object {obj!r} rests on the object in hand")

    def _check_slots(self, fail) -> None:
        on_floor = {o for o, s in self.support.items() if s == BOX}
        if set(self.slot) != on_floor:
            fail("every object on the box floor needs a slot, and only those")
        used = list(self.slot.values())
        for obj, slot in self.slot.items():
            if not 1 <= slot <= self.box_slots:
                fail(f"object {obj!r} is in slot {slot}; the box has slots 1..{self.box_slots}")
        if len(set(used)) != len(used):
            fail("two objects share a box slot")

"""Write the shipped 20-item physical scenes problems/s6.yaml ... s10.yaml: the authors'
experiment size (20 items, 9 heavy and 11 light, a 3 x 3 box, 1 to 4 two-item stacks;
shared/reference/AUTHORS.md), laid out by sim/scene_layout.py (on the table, within reach,
in the head camera's view, clear of each other) and kept only when every stack still stands
after the physical simulator's settling (the scene graph read back from the poses is the
scene's own).

Run:  python bench/physical_scenes.py [--out problems] [--first 6]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from lesample.core.scene import dump_scene
from lesample.sim.scene_layout import generate, settles_as_written

STACKS = (1, 2, 3, 4, 2)  # two-item stacks in s6 ... s10


def make(name: str, stacks: int, seed: int):
    """The first scene, from ``seed`` on, whose layout exists and stands."""
    for attempt in range(seed, seed + 50):
        try:
            scene = generate(name, n_items=20, n_heavy=9, slots=9, stacks=stacks, seed=attempt)
        except Exception as err:  # noqa: BLE001  no room: the next seed
            print(f"{name} seed {attempt}: {err}")
            continue
        if settles_as_written(scene):
            return scene, attempt
        print(f"{name} seed {attempt}: a stack did not stand")
    raise SystemExit(f"{name}: no standing layout in 50 seeds")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="problems")
    parser.add_argument("--first", type=int, default=6)
    args = parser.parse_args()
    for k, stacks in enumerate(STACKS):
        name = f"s{args.first + k}"
        scene, seed = make(name, stacks, 100 * (args.first + k))
        heavy = sum(1 for i in scene.items if i.cls in
                    ("master_chef_can", "cracker_box", "sugar_box", "mustard_bottle"))
        head = (f"# Scene {name}: 20 items ({heavy} heavy), {stacks} two-item stacks, a 3 x 3 box; "
                f"laid out by\n# bench/physical_scenes.py (sim/scene_layout.py, seed {seed}). "
                "Positions: table frame, metres.\n")
        Path(args.out, f"{name}.yaml").write_text(head + dump_scene(scene))
        print(f"{name}: seed {seed}, {stacks} stacks")


if __name__ == "__main__":
    from lesample.cli import script

    script(main)

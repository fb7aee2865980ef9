"""Small scenes and renders shared by the perception tests."""

from __future__ import annotations

from pathlib import Path

# Everything visible from the head camera: a stack of two, a can, a box, one item in the tote.
CLEAR_SCENE = """\
format: lesample-scene
version: 1
name: clear
box: {slots: 4}
items:
  - {id: o1, class: cracker_box, support: table, xy: [0.0, 0.45]}
  - {id: o2, class: gelatin_box, support: o1}
  - {id: o3, class: sugar_box, support: table, xy: [0.05, -0.5], yaw: 0.4}
  - {id: o4, class: tuna_fish_can, support: table, xy: [0.12, 0.62]}
  - {id: o5, class: potted_meat_can, support: box, slot: 3}
"""

# o1 (a gelatin box) lies hidden under o2 (the bigger cracker box) from the head camera.
HIDDEN_SCENE = """\
format: lesample-scene
version: 1
name: hidden
box: {slots: 2}
items:
  - {id: o1, class: gelatin_box, support: table, xy: [0.0, 0.45]}
  - {id: o2, class: cracker_box, support: o1}
  - {id: o3, class: potted_meat_can, support: table, xy: [0.05, -0.5]}
"""


def write_scene(folder: Path, text: str, name: str) -> Path:
    path = folder / f"{name}.yaml"
    path.write_text(text)
    return path

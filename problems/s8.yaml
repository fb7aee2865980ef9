# Scene s8: 20 items (9 heavy), 3 two-item stacks, a 3 x 3 box; laid out by
# bench/physical_scenes.py (sim/scene_layout.py, seed 800). Positions: table frame, metres.
format: "lesample-scene"
version: 1
name: "s8"
box: {"slots": 9}
items:
  - {"id": "o1", "class": "potted_meat_can", "support": "table", "xy": [-0.185, -0.651]}
  - {"id": "o2", "class": "sugar_box", "support": "table", "xy": [0.393, -0.696], "yaw": 1.570796}
  - {"id": "o3", "class": "master_chef_can", "support": "o12"}
  - {"id": "o4", "class": "master_chef_can", "support": "table", "xy": [0.28, -0.499], "yaw": 1.570796}
  - {"id": "o5", "class": "gelatin_box", "support": "table", "xy": [0.346, -0.867], "yaw": 1.570796}
  - {"id": "o6", "class": "potted_meat_can", "support": "o14"}
  - {"id": "o7", "class": "master_chef_can", "support": "table", "xy": [0.209, -0.668]}
  - {"id": "o8", "class": "sugar_box", "support": "table", "xy": [0.244, 0.507]}
  - {"id": "o9", "class": "cracker_box", "support": "table", "xy": [-0.146, 0.568], "yaw": 1.570796}
  - {"id": "o10", "class": "master_chef_can", "support": "table", "xy": [-0.176, -0.46], "yaw": 1.570796}
  - {"id": "o11", "class": "pudding_box", "support": "table", "xy": [0.015, -0.678]}
  - {"id": "o12", "class": "cracker_box", "support": "table", "xy": [0.009, -0.485], "yaw": 1.570796}
  - {"id": "o13", "class": "tuna_fish_can", "support": "table", "xy": [0.167, -0.819]}
  - {"id": "o14", "class": "tuna_fish_can", "support": "table", "xy": [0.046, 0.632], "yaw": 1.570796}
  - {"id": "o15", "class": "gelatin_box", "support": "table", "xy": [0.156, -0.527], "yaw": 1.570796}
  - {"id": "o16", "class": "potted_meat_can", "support": "table", "xy": [0.072, 0.435]}
  - {"id": "o17", "class": "sugar_box", "support": "table", "xy": [0.312, 0.72]}
  - {"id": "o18", "class": "pudding_box", "support": "o4"}
  - {"id": "o19", "class": "pudding_box", "support": "table", "xy": [0.375, 0.869]}
  - {"id": "o20", "class": "potted_meat_can", "support": "table", "xy": [0.093, 0.769], "yaw": 1.570796}

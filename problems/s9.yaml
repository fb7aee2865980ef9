# Scene s9: 20 items (9 heavy), 4 two-item stacks, a 3 x 3 box; laid out by
# bench/physical_scenes.py (sim/scene_layout.py, seed 900). Positions: table frame, metres.
format: "lesample-scene"
version: 1
name: "s9"
box: {"slots": 9}
items:
  - {"id": "o1", "class": "pudding_box", "support": "table", "xy": [0.397, 0.793], "yaw": 1.570796}
  - {"id": "o2", "class": "potted_meat_can", "support": "table", "xy": [0.281, -0.448], "yaw": 1.570796}
  - {"id": "o3", "class": "gelatin_box", "support": "table", "xy": [0.121, -0.415]}
  - {"id": "o4", "class": "gelatin_box", "support": "table", "xy": [0.271, -0.719], "yaw": 1.570796}
  - {"id": "o5", "class": "pudding_box", "support": "table", "xy": [0.119, -0.746]}
  - {"id": "o6", "class": "gelatin_box", "support": "table", "xy": [0.384, 0.461]}
  - {"id": "o7", "class": "sugar_box", "support": "table", "xy": [0.258, -0.583]}
  - {"id": "o8", "class": "master_chef_can", "support": "o15"}
  - {"id": "o9", "class": "master_chef_can", "support": "table", "xy": [0.217, 0.612]}
  - {"id": "o10", "class": "pudding_box", "support": "table", "xy": [0.022, -0.527]}
  - {"id": "o11", "class": "master_chef_can", "support": "table", "xy": [0.368, 0.588]}
  - {"id": "o12", "class": "mustard_bottle", "support": "table", "xy": [-0.119, -0.542], "yaw": 1.570796}
  - {"id": "o13", "class": "tuna_fish_can", "support": "o11"}
  - {"id": "o14", "class": "mustard_bottle", "support": "table", "xy": [0.045, 0.667]}
  - {"id": "o15", "class": "cracker_box", "support": "table", "xy": [-0.058, 0.483]}
  - {"id": "o16", "class": "master_chef_can", "support": "o18"}
  - {"id": "o17", "class": "sugar_box", "support": "table", "xy": [0.194, 0.786]}
  - {"id": "o18", "class": "potted_meat_can", "support": "table", "xy": [0.193, 0.456]}
  - {"id": "o19", "class": "pudding_box", "support": "table", "xy": [0.356, -0.879]}
  - {"id": "o20", "class": "potted_meat_can", "support": "o12"}

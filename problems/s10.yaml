# Scene s10: 20 items (9 heavy), 2 two-item stacks, a 3 x 3 box; laid out by
# bench/physical_scenes.py (sim/scene_layout.py, seed 1000). Positions: table frame, metres.
format: "lesample-scene"
version: 1
name: "s10"
box: {"slots": 9}
items:
  - {"id": "o1", "class": "pudding_box", "support": "table", "xy": [0.379, 0.672]}
  - {"id": "o2", "class": "gelatin_box", "support": "table", "xy": [0.367, -0.902]}
  - {"id": "o3", "class": "master_chef_can", "support": "table", "xy": [0.197, 0.474], "yaw": 1.570796}
  - {"id": "o4", "class": "sugar_box", "support": "table", "xy": [0.128, 0.688]}
  - {"id": "o5", "class": "sugar_box", "support": "table", "xy": [-0.048, -0.56], "yaw": 1.570796}
  - {"id": "o6", "class": "mustard_bottle", "support": "table", "xy": [0.103, -0.466], "yaw": 1.570796}
  - {"id": "o7", "class": "cracker_box", "support": "table", "xy": [-0.002, 0.462]}
  - {"id": "o8", "class": "master_chef_can", "support": "table", "xy": [0.343, -0.742], "yaw": 1.570796}
  - {"id": "o9", "class": "pudding_box", "support": "table", "xy": [0.361, -0.426]}
  - {"id": "o10", "class": "mustard_bottle", "support": "table", "xy": [0.297, 0.825]}
  - {"id": "o11", "class": "sugar_box", "support": "table", "xy": [0.266, -0.587]}
  - {"id": "o12", "class": "master_chef_can", "support": "table", "xy": [0.344, 0.476], "yaw": 1.570796}
  - {"id": "o13", "class": "potted_meat_can", "support": "table", "xy": [-0.168, -0.62], "yaw": 1.570796}
  - {"id": "o14", "class": "pudding_box", "support": "table", "xy": [-0.052, 0.678]}
  - {"id": "o15", "class": "pudding_box", "support": "table", "xy": [0.092, -0.778], "yaw": 1.570796}
  - {"id": "o16", "class": "tuna_fish_can", "support": "table", "xy": [-0.182, 0.6], "yaw": 1.570796}
  - {"id": "o17", "class": "tuna_fish_can", "support": "table", "xy": [0.081, -0.635], "yaw": 1.570796}
  - {"id": "o18", "class": "potted_meat_can", "support": "o1"}
  - {"id": "o19", "class": "gelatin_box", "support": "table", "xy": [0.212, -0.839]}
  - {"id": "o20", "class": "tuna_fish_can", "support": "o6"}

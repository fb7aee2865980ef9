# Scene s7: 20 items (9 heavy), 2 two-item stacks, a 3 x 3 box; laid out by
# bench/physical_scenes.py (sim/scene_layout.py, seed 701). Positions: table frame, metres.
format: "lesample-scene"
version: 1
name: "s7"
box: {"slots": 9}
items:
  - {"id": "o1", "class": "mustard_bottle", "support": "table", "xy": [-0.125, 0.626]}
  - {"id": "o2", "class": "tuna_fish_can", "support": "table", "xy": [0.155, -0.417]}
  - {"id": "o3", "class": "pudding_box", "support": "table", "xy": [0.258, 0.784], "yaw": 1.570796}
  - {"id": "o4", "class": "mustard_bottle", "support": "table", "xy": [0.273, -0.673], "yaw": 1.570796}
  - {"id": "o5", "class": "tuna_fish_can", "support": "table", "xy": [-0.041, 0.742]}
  - {"id": "o6", "class": "pudding_box", "support": "table", "xy": [-0.098, -0.682], "yaw": 1.570796}
  - {"id": "o7", "class": "potted_meat_can", "support": "table", "xy": [-0.189, -0.528], "yaw": 1.570796}
  - {"id": "o8", "class": "sugar_box", "support": "table", "xy": [0.397, 0.767], "yaw": 1.570796}
  - {"id": "o9", "class": "sugar_box", "support": "table", "xy": [0.061, -0.715], "yaw": 1.570796}
  - {"id": "o10", "class": "master_chef_can", "support": "table", "xy": [0.113, 0.494]}
  - {"id": "o11", "class": "pudding_box", "support": "table", "xy": [0.291, -0.846], "yaw": 1.570796}
  - {"id": "o12", "class": "gelatin_box", "support": "table", "xy": [0.4, -0.668], "yaw": 1.570796}
  - {"id": "o13", "class": "pudding_box", "support": "table", "xy": [0.363, -0.491], "yaw": 1.570796}
  - {"id": "o14", "class": "tuna_fish_can", "support": "table", "xy": [0.155, -0.544], "yaw": 1.570796}
  - {"id": "o15", "class": "mustard_bottle", "support": "table", "xy": [-0.106, 0.424]}
  - {"id": "o16", "class": "mustard_bottle", "support": "table", "xy": [0.118, 0.701], "yaw": 1.570796}
  - {"id": "o17", "class": "potted_meat_can", "support": "o7"}
  - {"id": "o18", "class": "cracker_box", "support": "table", "xy": [0.316, 0.532]}
  - {"id": "o19", "class": "master_chef_can", "support": "table", "xy": [0.029, -0.456]}
  - {"id": "o20", "class": "tuna_fish_can", "support": "o12"}

# Scene s6: 20 items (9 heavy), 1 two-item stacks, a 3 x 3 box; laid out by
# bench/physical_scenes.py (sim/scene_layout.py, seed 600). Positions: table frame, metres.
format: "lesample-scene"
version: 1
name: "s6"
box: {"slots": 9}
items:
  - {"id": "o1", "class": "potted_meat_can", "support": "table", "xy": [0.399, 0.7], "yaw": 1.570796}
  - {"id": "o2", "class": "potted_meat_can", "support": "table", "xy": [-0.069, -0.635], "yaw": 1.570796}
  - {"id": "o3", "class": "cracker_box", "support": "table", "xy": [-0.132, 0.575]}
  - {"id": "o4", "class": "potted_meat_can", "support": "table", "xy": [0.047, 0.751]}
  - {"id": "o5", "class": "tuna_fish_can", "support": "o18"}
  - {"id": "o6", "class": "master_chef_can", "support": "table", "xy": [0.233, -0.429], "yaw": 1.570796}
  - {"id": "o7", "class": "pudding_box", "support": "table", "xy": [0.256, -0.775], "yaw": 1.570796}
  - {"id": "o8", "class": "potted_meat_can", "support": "table", "xy": [0.059, 0.491], "yaw": 1.570796}
  - {"id": "o9", "class": "gelatin_box", "support": "table", "xy": [-0.108, 0.416]}
  - {"id": "o10", "class": "tuna_fish_can", "support": "table", "xy": [0.367, -0.581], "yaw": 1.570796}
  - {"id": "o11", "class": "cracker_box", "support": "table", "xy": [0.282, 0.451]}
  - {"id": "o12", "class": "mustard_bottle", "support": "table", "xy": [-0.072, -0.428]}
  - {"id": "o13", "class": "mustard_bottle", "support": "table", "xy": [0.177, -0.625]}
  - {"id": "o14", "class": "sugar_box", "support": "table", "xy": [0.229, 0.79]}
  - {"id": "o15", "class": "mustard_bottle", "support": "table", "xy": [-0.185, -0.606], "yaw": 1.570796}
  - {"id": "o16", "class": "mustard_bottle", "support": "table", "xy": [0.4, -0.795], "yaw": 1.570796}
  - {"id": "o17", "class": "master_chef_can", "support": "table", "xy": [0.227, 0.649], "yaw": 1.570796}
  - {"id": "o18", "class": "gelatin_box", "support": "table", "xy": [0.37, -0.423]}
  - {"id": "o19", "class": "pudding_box", "support": "table", "xy": [0.088, -0.753], "yaw": 1.570796}
  - {"id": "o20", "class": "gelatin_box", "support": "table", "xy": [0.09, -0.495], "yaw": 1.570796}

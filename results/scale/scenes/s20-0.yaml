format: "lesample-scene"
version: 1
name: "generated-20-2000"
box: {"slots": 9, "grid": [3, 3]}
items:
  - {"id": "o1", "class": "mustard_bottle", "support": "table", "xy": [-0.1333, -0.61]}
  - {"id": "o2", "class": "cracker_box", "support": "table", "xy": [-0.1333, 0.41]}
  - {"id": "o3", "class": "tuna_fish_can", "support": "o2"}
  - {"id": "o4", "class": "potted_meat_can", "support": "table", "xy": [-0.1333, -0.51]}
  - {"id": "o5", "class": "cracker_box", "support": "o4"}
  - {"id": "o6", "class": "gelatin_box", "support": "table", "xy": [-0.1333, 0.51]}
  - {"id": "o7", "class": "gelatin_box", "support": "table", "xy": [-0.1333, -0.41]}
  - {"id": "o8", "class": "cracker_box", "support": "table", "xy": [-0.1333, 0.61]}
  - {"id": "o9", "class": "mustard_bottle", "support": "o8"}
  - {"id": "o10", "class": "potted_meat_can", "support": "table", "xy": [0.0, -0.61]}
  - {"id": "o11", "class": "pudding_box", "support": "table", "xy": [0.0, 0.41]}
  - {"id": "o12", "class": "master_chef_can", "support": "table", "xy": [0.0, -0.51]}
  - {"id": "o13", "class": "tuna_fish_can", "support": "table", "xy": [0.0, 0.51]}
  - {"id": "o14", "class": "master_chef_can", "support": "o13"}
  - {"id": "o15", "class": "pudding_box", "support": "table", "xy": [0.0, -0.41]}
  - {"id": "o16", "class": "mustard_bottle", "support": "table", "xy": [0.0, 0.61]}
  - {"id": "o17", "class": "pudding_box", "support": "o16"}
  - {"id": "o18", "class": "gelatin_box", "support": "table", "xy": [0.1333, -0.61]}
  - {"id": "o19", "class": "potted_meat_can", "support": "o18"}
  - {"id": "o20", "class": "cracker_box", "support": "table", "xy": [0.1333, 0.41]}

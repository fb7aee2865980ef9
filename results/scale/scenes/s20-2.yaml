format: "lesample-scene"
version: 1
name: "generated-20-2002"
box: {"slots": 9, "grid": [3, 3]}
items:
  - {"id": "o1", "class": "potted_meat_can", "support": "table", "xy": [-0.1, -0.61]}
  - {"id": "o2", "class": "pudding_box", "support": "table", "xy": [-0.1, 0.41]}
  - {"id": "o3", "class": "tuna_fish_can", "support": "o2"}
  - {"id": "o4", "class": "mustard_bottle", "support": "o3"}
  - {"id": "o5", "class": "mustard_bottle", "support": "table", "xy": [-0.1, -0.51]}
  - {"id": "o6", "class": "tuna_fish_can", "support": "table", "xy": [-0.1, 0.51]}
  - {"id": "o7", "class": "sugar_box", "support": "o6"}
  - {"id": "o8", "class": "cracker_box", "support": "table", "xy": [-0.1, -0.41]}
  - {"id": "o9", "class": "sugar_box", "support": "table", "xy": [-0.1, 0.61]}
  - {"id": "o10", "class": "master_chef_can", "support": "o9"}
  - {"id": "o11", "class": "gelatin_box", "support": "table", "xy": [0.1, -0.61]}
  - {"id": "o12", "class": "pudding_box", "support": "table", "xy": [0.1, 0.41]}
  - {"id": "o13", "class": "sugar_box", "support": "o12"}
  - {"id": "o14", "class": "potted_meat_can", "support": "table", "xy": [0.1, -0.51]}
  - {"id": "o15", "class": "tuna_fish_can", "support": "o14"}
  - {"id": "o16", "class": "gelatin_box", "support": "table", "xy": [0.1, 0.51]}
  - {"id": "o17", "class": "tuna_fish_can", "support": "o16"}
  - {"id": "o18", "class": "gelatin_box", "support": "o17"}
  - {"id": "o19", "class": "sugar_box", "support": "table", "xy": [0.1, -0.41]}
  - {"id": "o20", "class": "cracker_box", "support": "table", "xy": [0.1, 0.61]}

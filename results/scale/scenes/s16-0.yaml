format: "lesample-scene"
version: 1
name: "generated-16-1600"
box: {"slots": 8, "grid": [1, 8]}
items:
  - {"id": "o1", "class": "mustard_bottle", "support": "table", "xy": [-0.1333, -0.585]}
  - {"id": "o2", "class": "master_chef_can", "support": "o1"}
  - {"id": "o3", "class": "sugar_box", "support": "table", "xy": [-0.1333, 0.435]}
  - {"id": "o4", "class": "potted_meat_can", "support": "table", "xy": [-0.1333, -0.435]}
  - {"id": "o5", "class": "master_chef_can", "support": "table", "xy": [-0.1333, 0.585]}
  - {"id": "o6", "class": "potted_meat_can", "support": "o5"}
  - {"id": "o7", "class": "master_chef_can", "support": "o6"}
  - {"id": "o8", "class": "pudding_box", "support": "table", "xy": [0.0, -0.585]}
  - {"id": "o9", "class": "gelatin_box", "support": "o8"}
  - {"id": "o10", "class": "gelatin_box", "support": "table", "xy": [0.0, 0.435]}
  - {"id": "o11", "class": "tuna_fish_can", "support": "table", "xy": [0.0, -0.435]}
  - {"id": "o12", "class": "tuna_fish_can", "support": "o11"}
  - {"id": "o13", "class": "master_chef_can", "support": "o12"}
  - {"id": "o14", "class": "potted_meat_can", "support": "table", "xy": [0.0, 0.585]}
  - {"id": "o15", "class": "cracker_box", "support": "table", "xy": [0.1333, -0.585]}
  - {"id": "o16", "class": "mustard_bottle", "support": "o15"}

format: "lesample-scene"
version: 1
name: "generated-12-1202"
box: {"slots": 6, "grid": [1, 6]}
items:
  - {"id": "o1", "class": "mustard_bottle", "support": "table", "xy": [-0.1, -0.585]}
  - {"id": "o2", "class": "tuna_fish_can", "support": "table", "xy": [-0.1, 0.435]}
  - {"id": "o3", "class": "pudding_box", "support": "o2"}
  - {"id": "o4", "class": "gelatin_box", "support": "table", "xy": [-0.1, -0.435]}
  - {"id": "o5", "class": "mustard_bottle", "support": "o4"}
  - {"id": "o6", "class": "potted_meat_can", "support": "o5"}
  - {"id": "o7", "class": "pudding_box", "support": "table", "xy": [-0.1, 0.585]}
  - {"id": "o8", "class": "master_chef_can", "support": "o7"}
  - {"id": "o9", "class": "pudding_box", "support": "o8"}
  - {"id": "o10", "class": "sugar_box", "support": "table", "xy": [0.1, -0.585]}
  - {"id": "o11", "class": "cracker_box", "support": "o10"}
  - {"id": "o12", "class": "cracker_box", "support": "o11"}

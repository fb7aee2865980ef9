format: "lesample-scene"
version: 1
name: "generated-12-1200"
box: {"slots": 6, "grid": [1, 6]}
items:
  - {"id": "o1", "class": "master_chef_can", "support": "table", "xy": [-0.1, -0.585]}
  - {"id": "o2", "class": "potted_meat_can", "support": "table", "xy": [-0.1, 0.435]}
  - {"id": "o3", "class": "cracker_box", "support": "o2"}
  - {"id": "o4", "class": "mustard_bottle", "support": "o3"}
  - {"id": "o5", "class": "mustard_bottle", "support": "table", "xy": [-0.1, -0.435]}
  - {"id": "o6", "class": "pudding_box", "support": "o5"}
  - {"id": "o7", "class": "mustard_bottle", "support": "table", "xy": [-0.1, 0.585]}
  - {"id": "o8", "class": "pudding_box", "support": "table", "xy": [0.1, -0.585]}
  - {"id": "o9", "class": "mustard_bottle", "support": "o8"}
  - {"id": "o10", "class": "potted_meat_can", "support": "table", "xy": [0.1, 0.435]}
  - {"id": "o11", "class": "tuna_fish_can", "support": "o10"}
  - {"id": "o12", "class": "gelatin_box", "support": "o11"}

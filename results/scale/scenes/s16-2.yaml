format: "lesample-scene"
version: 1
name: "generated-16-1602"
box: {"slots": 8, "grid": [1, 8]}
items:
  - {"id": "o1", "class": "mustard_bottle", "support": "table", "xy": [-0.1, -0.585]}
  - {"id": "o2", "class": "sugar_box", "support": "o1"}
  - {"id": "o3", "class": "tuna_fish_can", "support": "o2"}
  - {"id": "o4", "class": "gelatin_box", "support": "table", "xy": [-0.1, 0.435]}
  - {"id": "o5", "class": "sugar_box", "support": "o4"}
  - {"id": "o6", "class": "potted_meat_can", "support": "table", "xy": [-0.1, -0.435]}
  - {"id": "o7", "class": "pudding_box", "support": "o6"}
  - {"id": "o8", "class": "cracker_box", "support": "o7"}
  - {"id": "o9", "class": "sugar_box", "support": "table", "xy": [-0.1, 0.585]}
  - {"id": "o10", "class": "gelatin_box", "support": "o9"}
  - {"id": "o11", "class": "potted_meat_can", "support": "o10"}
  - {"id": "o12", "class": "mustard_bottle", "support": "table", "xy": [0.1, -0.585]}
  - {"id": "o13", "class": "pudding_box", "support": "o12"}
  - {"id": "o14", "class": "cracker_box", "support": "o13"}
  - {"id": "o15", "class": "master_chef_can", "support": "table", "xy": [0.1, 0.435]}
  - {"id": "o16", "class": "potted_meat_can", "support": "o15"}

format: "lesample-scene"
version: 1
name: "generated-16-1601"
box: {"slots": 8, "grid": [1, 8]}
items:
  - {"id": "o1", "class": "pudding_box", "support": "table", "xy": [-0.1, -0.585]}
  - {"id": "o2", "class": "pudding_box", "support": "o1"}
  - {"id": "o3", "class": "pudding_box", "support": "o2"}
  - {"id": "o4", "class": "mustard_bottle", "support": "table", "xy": [-0.1, 0.435]}
  - {"id": "o5", "class": "master_chef_can", "support": "o4"}
  - {"id": "o6", "class": "mustard_bottle", "support": "table", "xy": [-0.1, -0.435]}
  - {"id": "o7", "class": "master_chef_can", "support": "o6"}
  - {"id": "o8", "class": "pudding_box", "support": "table", "xy": [-0.1, 0.585]}
  - {"id": "o9", "class": "pudding_box", "support": "o8"}
  - {"id": "o10", "class": "mustard_bottle", "support": "o9"}
  - {"id": "o11", "class": "tuna_fish_can", "support": "table", "xy": [0.1, -0.585]}
  - {"id": "o12", "class": "cracker_box", "support": "o11"}
  - {"id": "o13", "class": "cracker_box", "support": "o12"}
  - {"id": "o14", "class": "pudding_box", "support": "table", "xy": [0.1, 0.435]}
  - {"id": "o15", "class": "sugar_box", "support": "o14"}
  - {"id": "o16", "class": "gelatin_box", "support": "o15"}

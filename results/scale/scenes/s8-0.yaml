format: "lesample-scene"
version: 1
name: "generated-8-800"
box: {"slots": 4, "grid": [1, 4]}
items:
  - {"id": "o1", "class": "pudding_box", "support": "table", "xy": [0.0, -0.585]}
  - {"id": "o2", "class": "master_chef_can", "support": "o1"}
  - {"id": "o3", "class": "cracker_box", "support": "table", "xy": [0.0, 0.435]}
  - {"id": "o4", "class": "cracker_box", "support": "table", "xy": [0.0, -0.435]}
  - {"id": "o5", "class": "gelatin_box", "support": "o4"}
  - {"id": "o6", "class": "tuna_fish_can", "support": "table", "xy": [0.0, 0.585]}
  - {"id": "o7", "class": "mustard_bottle", "support": "o6"}
  - {"id": "o8", "class": "tuna_fish_can", "support": "o7"}

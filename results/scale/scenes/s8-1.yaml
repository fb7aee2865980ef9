format: "lesample-scene"
version: 1
name: "generated-8-801"
box: {"slots": 4, "grid": [1, 4]}
items:
  - {"id": "o1", "class": "pudding_box", "support": "table", "xy": [0.0, -0.585]}
  - {"id": "o2", "class": "tuna_fish_can", "support": "o1"}
  - {"id": "o3", "class": "pudding_box", "support": "table", "xy": [0.0, 0.435]}
  - {"id": "o4", "class": "master_chef_can", "support": "table", "xy": [0.0, -0.435]}
  - {"id": "o5", "class": "master_chef_can", "support": "o4"}
  - {"id": "o6", "class": "cracker_box", "support": "o5"}
  - {"id": "o7", "class": "pudding_box", "support": "table", "xy": [0.0, 0.585]}
  - {"id": "o8", "class": "cracker_box", "support": "o7"}

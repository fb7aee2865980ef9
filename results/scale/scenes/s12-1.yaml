format: "lesample-scene"
version: 1
name: "generated-12-1201"
box: {"slots": 6, "grid": [1, 6]}
items:
  - {"id": "o1", "class": "gelatin_box", "support": "table", "xy": [-0.1, -0.585]}
  - {"id": "o2", "class": "cracker_box", "support": "o1"}
  - {"id": "o3", "class": "master_chef_can", "support": "o2"}
  - {"id": "o4", "class": "master_chef_can", "support": "table", "xy": [-0.1, 0.435]}
  - {"id": "o5", "class": "sugar_box", "support": "o4"}
  - {"id": "o6", "class": "gelatin_box", "support": "table", "xy": [-0.1, -0.435]}
  - {"id": "o7", "class": "sugar_box", "support": "o6"}
  - {"id": "o8", "class": "cracker_box", "support": "table", "xy": [-0.1, 0.585]}
  - {"id": "o9", "class": "gelatin_box", "support": "o8"}
  - {"id": "o10", "class": "gelatin_box", "support": "table", "xy": [0.1, -0.585]}
  - {"id": "o11", "class": "pudding_box", "support": "table", "xy": [0.1, 0.435]}
  - {"id": "o12", "class": "pudding_box", "support": "o11"}

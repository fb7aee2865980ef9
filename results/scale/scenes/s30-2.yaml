format: "lesample-scene"
version: 1
name: "generated-30-3002"
box: {"slots": 9, "grid": [3, 3]}
items:
  - {"id": "o1", "class": "gelatin_box", "support": "table", "xy": [-0.1333, -0.61]}
  - {"id": "o2", "class": "sugar_box", "support": "o1"}
  - {"id": "o3", "class": "tuna_fish_can", "support": "table", "xy": [-0.1333, 0.41]}
  - {"id": "o4", "class": "gelatin_box", "support": "o3"}
  - {"id": "o5", "class": "sugar_box", "support": "table", "xy": [-0.1333, -0.51]}
  - {"id": "o6", "class": "mustard_bottle", "support": "o5"}
  - {"id": "o7", "class": "tuna_fish_can", "support": "table", "xy": [-0.1333, 0.51]}
  - {"id": "o8", "class": "pudding_box", "support": "table", "xy": [-0.1333, -0.41]}
  - {"id": "o9", "class": "cracker_box", "support": "table", "xy": [-0.1333, 0.61]}
  - {"id": "o10", "class": "master_chef_can", "support": "o9"}
  - {"id": "o11", "class": "potted_meat_can", "support": "table", "xy": [0.0, -0.61]}
  - {"id": "o12", "class": "pudding_box", "support": "o11"}
  - {"id": "o13", "class": "potted_meat_can", "support": "o12"}
  - {"id": "o14", "class": "master_chef_can", "support": "table", "xy": [0.0, 0.41]}
  - {"id": "o15", "class": "mustard_bottle", "support": "o14"}
  - {"id": "o16", "class": "pudding_box", "support": "o15"}
  - {"id": "o17", "class": "tuna_fish_can", "support": "table", "xy": [0.0, -0.51]}
  - {"id": "o18", "class": "tuna_fish_can", "support": "o17"}
  - {"id": "o19", "class": "tuna_fish_can", "support": "o18"}
  - {"id": "o20", "class": "tuna_fish_can", "support": "table", "xy": [0.0, 0.51]}
  - {"id": "o21", "class": "potted_meat_can", "support": "table", "xy": [0.0, -0.41]}
  - {"id": "o22", "class": "gelatin_box", "support": "table", "xy": [0.0, 0.61]}
  - {"id": "o23", "class": "cracker_box", "support": "table", "xy": [0.1333, -0.61]}
  - {"id": "o24", "class": "gelatin_box", "support": "table", "xy": [0.1333, 0.41]}
  - {"id": "o25", "class": "gelatin_box", "support": "o24"}
  - {"id": "o26", "class": "master_chef_can", "support": "o25"}
  - {"id": "o27", "class": "gelatin_box", "support": "table", "xy": [0.1333, -0.51]}
  - {"id": "o28", "class": "gelatin_box", "support": "o27"}
  - {"id": "o29", "class": "pudding_box", "support": "table", "xy": [0.1333, 0.51]}
  - {"id": "o30", "class": "potted_meat_can", "support": "table", "xy": [0.1333, -0.41]}

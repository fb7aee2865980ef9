format: "lesample-scene"
version: 1
name: "generated-30-3000"
box: {"slots": 9, "grid": [3, 3]}
items:
  - {"id": "o1", "class": "potted_meat_can", "support": "table", "xy": [-0.1333, -0.61]}
  - {"id": "o2", "class": "pudding_box", "support": "o1"}
  - {"id": "o3", "class": "potted_meat_can", "support": "o2"}
  - {"id": "o4", "class": "pudding_box", "support": "table", "xy": [-0.1333, 0.41]}
  - {"id": "o5", "class": "master_chef_can", "support": "o4"}
  - {"id": "o6", "class": "gelatin_box", "support": "o5"}
  - {"id": "o7", "class": "tuna_fish_can", "support": "table", "xy": [-0.1333, -0.51]}
  - {"id": "o8", "class": "gelatin_box", "support": "o7"}
  - {"id": "o9", "class": "pudding_box", "support": "table", "xy": [-0.1333, 0.51]}
  - {"id": "o10", "class": "tuna_fish_can", "support": "o9"}
  - {"id": "o11", "class": "tuna_fish_can", "support": "o10"}
  - {"id": "o12", "class": "gelatin_box", "support": "table", "xy": [-0.1333, -0.41]}
  - {"id": "o13", "class": "master_chef_can", "support": "o12"}
  - {"id": "o14", "class": "cracker_box", "support": "o13"}
  - {"id": "o15", "class": "master_chef_can", "support": "table", "xy": [-0.1333, 0.61]}
  - {"id": "o16", "class": "potted_meat_can", "support": "o15"}
  - {"id": "o17", "class": "cracker_box", "support": "table", "xy": [0.0, -0.61]}
  - {"id": "o18", "class": "potted_meat_can", "support": "o17"}
  - {"id": "o19", "class": "master_chef_can", "support": "o18"}
  - {"id": "o20", "class": "mustard_bottle", "support": "table", "xy": [0.0, 0.41]}
  - {"id": "o21", "class": "pudding_box", "support": "table", "xy": [0.0, -0.51]}
  - {"id": "o22", "class": "sugar_box", "support": "table", "xy": [0.0, 0.51]}
  - {"id": "o23", "class": "potted_meat_can", "support": "o22"}
  - {"id": "o24", "class": "tuna_fish_can", "support": "table", "xy": [0.0, -0.41]}
  - {"id": "o25", "class": "tuna_fish_can", "support": "o24"}
  - {"id": "o26", "class": "sugar_box", "support": "o25"}
  - {"id": "o27", "class": "gelatin_box", "support": "table", "xy": [0.0, 0.61]}
  - {"id": "o28", "class": "potted_meat_can", "support": "o27"}
  - {"id": "o29", "class": "gelatin_box", "support": "o28"}
  - {"id": "o30", "class": "tuna_fish_can", "support": "table", "xy": [0.1333, -0.61]}

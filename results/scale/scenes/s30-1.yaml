format: "lesample-scene"
version: 1
name: "generated-30-3001"
box: {"slots": 9, "grid": [3, 3]}
items:
  - {"id": "o1", "class": "mustard_bottle", "support": "table", "xy": [-0.1333, -0.61]}
  - {"id": "o2", "class": "master_chef_can", "support": "table", "xy": [-0.1333, 0.41]}
  - {"id": "o3", "class": "gelatin_box", "support": "table", "xy": [-0.1333, -0.51]}
  - {"id": "o4", "class": "gelatin_box", "support": "o3"}
  - {"id": "o5", "class": "pudding_box", "support": "o4"}
  - {"id": "o6", "class": "pudding_box", "support": "table", "xy": [-0.1333, 0.51]}
  - {"id": "o7", "class": "pudding_box", "support": "table", "xy": [-0.1333, -0.41]}
  - {"id": "o8", "class": "sugar_box", "support": "o7"}
  - {"id": "o9", "class": "gelatin_box", "support": "o8"}
  - {"id": "o10", "class": "pudding_box", "support": "table", "xy": [-0.1333, 0.61]}
  - {"id": "o11", "class": "master_chef_can", "support": "o10"}
  - {"id": "o12", "class": "potted_meat_can", "support": "o11"}
  - {"id": "o13", "class": "potted_meat_can", "support": "table", "xy": [0.0, -0.61]}
  - {"id": "o14", "class": "master_chef_can", "support": "o13"}
  - {"id": "o15", "class": "pudding_box", "support": "table", "xy": [0.0, 0.41]}
  - {"id": "o16", "class": "gelatin_box", "support": "o15"}
  - {"id": "o17", "class": "pudding_box", "support": "table", "xy": [0.0, -0.51]}
  - {"id": "o18", "class": "tuna_fish_can", "support": "o17"}
  - {"id": "o19", "class": "sugar_box", "support": "table", "xy": [0.0, 0.51]}
  - {"id": "o20", "class": "potted_meat_can", "support": "o19"}
  - {"id": "o21", "class": "pudding_box", "support": "o20"}
  - {"id": "o22", "class": "potted_meat_can", "support": "table", "xy": [0.0, -0.41]}
  - {"id": "o23", "class": "master_chef_can", "support": "o22"}
  - {"id": "o24", "class": "potted_meat_can", "support": "table", "xy": [0.0, 0.61]}
  - {"id": "o25", "class": "pudding_box", "support": "o24"}
  - {"id": "o26", "class": "sugar_box", "support": "o25"}
  - {"id": "o27", "class": "sugar_box", "support": "table", "xy": [0.1333, -0.61]}
  - {"id": "o28", "class": "tuna_fish_can", "support": "o27"}
  - {"id": "o29", "class": "gelatin_box", "support": "table", "xy": [0.1333, 0.41]}
  - {"id": "o30", "class": "gelatin_box", "support": "table", "xy": [0.1333, -0.51]}

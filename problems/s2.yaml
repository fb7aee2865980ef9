# Scene s2: a stack of three (heavy, heavy, light) and a heavy bottle on a light can.
# Item positions are in the table frame (metres): x away from the robot, y to its left.
format: lesample-scene
version: 1
name: s2
box: {slots: 4}
items:
  - {id: o1, class: tuna_fish_can, support: table, xy: [-0.09, -0.42]}
  - {id: o2, class: mustard_bottle, support: o1}
  - {id: o3, class: cracker_box, support: table, xy: [0.03, 0.43], yaw: 1.5708}
  - {id: o4, class: sugar_box, support: o3}
  - {id: o5, class: gelatin_box, support: o4}
  - {id: o6, class: master_chef_can, support: table, xy: [0.06, -0.41]}
  - {id: o7, class: pudding_box, support: table, xy: [-0.09, -0.55]}
  - {id: o8, class: potted_meat_can, support: table, xy: [-0.12, 0.47]}

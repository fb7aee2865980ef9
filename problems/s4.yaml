# Scene s4: a light stack of three on the bottle, a heavy box on the gelatin.
# Item positions are in the table frame (metres): x away from the robot, y to its left.
format: lesample-scene
version: 1
name: s4
box: {slots: 4}
items:
  - {id: o1, class: mustard_bottle, support: table, xy: [-0.09, -0.42]}
  - {id: o2, class: potted_meat_can, support: o1}
  - {id: o3, class: tuna_fish_can, support: o2}
  - {id: o4, class: gelatin_box, support: table, xy: [0.03, 0.43], yaw: 1.5708}
  - {id: o5, class: cracker_box, support: o4}
  - {id: o6, class: master_chef_can, support: table, xy: [0.06, -0.41]}
  - {id: o7, class: sugar_box, support: table, xy: [-0.09, -0.55]}
  - {id: o8, class: pudding_box, support: table, xy: [-0.12, 0.47]}

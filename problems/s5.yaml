# Scene s5: two stacks of three, heavy and light mixed, and two items standing alone.
# Item positions are in the table frame (metres): x away from the robot, y to its left.
format: lesample-scene
version: 1
name: s5
box: {slots: 4}
items:
  - {id: o1, class: cracker_box, support: table, xy: [0.03, 0.43], yaw: 1.5708}
  - {id: o2, class: pudding_box, support: o1}
  - {id: o3, class: gelatin_box, support: o2}
  - {id: o4, class: sugar_box, support: table, xy: [-0.09, -0.42]}
  - {id: o5, class: mustard_bottle, support: o4}
  - {id: o6, class: tuna_fish_can, support: o5}
  - {id: o7, class: potted_meat_can, support: table, xy: [-0.12, 0.47]}
  - {id: o8, class: master_chef_can, support: table, xy: [0.06, -0.41]}

# The item catalogue: the single source of truth about grocery classes for planning
# (heavy/light), simulation (shape, size, mass, colour) and perception (the class list).
#
# Sizes and masses: the YCB object set (Calli et al., 2015, "The YCB object and model set"),
# as printed in the YCB object list. Sizes are given for the resting pose the simulator uses
# (largest face down), as [x, y, z] in metres; a cylinder's x and y are its diameter.
# Colours: the items' dominant colour (RGBA), and the colour of the printed label band
# around each item's middle (visual only; it is what tells look-alikes such as the sugar box
# and the mustard bottle apart in an image).
#
# The attribute heavy/light is not written per class: it follows from the mass and the
# threshold below, so that it cannot disagree with the simulator's masses.
format: lesample-catalogue
version: 1
heavy_min_mass_kg: 0.400
classes:
  - name: master_chef_can     # YCB 002, diameter 102 mm x 139 mm, 414 g, blue label
    ycb_id: "002"
    shape: cylinder
    size: [0.102, 0.102, 0.139]
    mass: 0.414
    rgba: [0.12, 0.30, 0.75, 1.0]
    label_rgba: [0.80, 0.62, 0.25, 1.0]  # gold band
  - name: cracker_box         # YCB 003, 60 x 158 x 210 mm, 411 g, red
    ycb_id: "003"
    shape: box
    size: [0.210, 0.158, 0.060]
    mass: 0.411
    rgba: [0.70, 0.06, 0.09, 1.0]
    label_rgba: [0.95, 0.92, 0.85, 1.0]  # cream label
  - name: sugar_box           # YCB 004, 38 x 89 x 175 mm, 514 g, yellow
    ycb_id: "004"
    shape: box
    size: [0.175, 0.089, 0.038]
    mass: 0.514
    rgba: [0.95, 0.85, 0.20, 1.0]
    label_rgba: [0.15, 0.35, 0.80, 1.0]  # blue band
  - name: mustard_bottle      # YCB 006, 50 x 85 x 175 mm, 603 g, yellow
    ycb_id: "006"
    shape: box
    size: [0.175, 0.085, 0.050]
    mass: 0.603
    rgba: [0.98, 0.78, 0.05, 1.0]
    label_rgba: [0.85, 0.10, 0.10, 1.0]  # red label
  - name: tuna_fish_can       # YCB 007, diameter 85 mm x 33 mm, 171 g, metallic
    ycb_id: "007"
    shape: cylinder
    size: [0.085, 0.085, 0.033]
    mass: 0.171
    rgba: [0.62, 0.63, 0.66, 1.0]
    label_rgba: [0.10, 0.35, 0.75, 1.0]  # blue label
  - name: pudding_box         # YCB 008, 35 x 110 x 89 mm, 187 g, brown
    ycb_id: "008"
    shape: box
    size: [0.110, 0.089, 0.035]
    mass: 0.187
    rgba: [0.45, 0.29, 0.14, 1.0]
    label_rgba: [0.95, 0.95, 0.95, 1.0]  # white label
  - name: gelatin_box         # YCB 009, 28 x 85 x 73 mm, 97 g, red
    ycb_id: "009"
    shape: box
    size: [0.085, 0.073, 0.028]
    mass: 0.097
    rgba: [0.95, 0.20, 0.20, 1.0]
    label_rgba: [0.98, 0.98, 0.98, 1.0]  # white label
  - name: potted_meat_can     # YCB 010, 50 x 97 x 82 mm, 370 g, dark blue
    ycb_id: "010"
    shape: box
    size: [0.097, 0.082, 0.050]
    mass: 0.370
    rgba: [0.10, 0.10, 0.40, 1.0]
    label_rgba: [0.95, 0.80, 0.15, 1.0]  # yellow label

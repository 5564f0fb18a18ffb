# The household's objects, in LV order: one conceptual-space dimension each.
# kind: food | utensil.  graspable: can the robot's two-finger gripper pick it
# (the paper's Fetch could not grasp banana, bowl or spoon; flat cutlery and
# plates are no easier, so they are user-fetched too).
# shape: box | cylinder | sphere | capsule | hollow_cylinder (open-top container)
# size: bounding-box extents [x, y, z] in metres.  colour: RGB in 0..1.  mass: kg.
schema_version: 1
objects:
  - {name: milk,          kind: food,    graspable: true,  shape: box,             size: [0.070, 0.070, 0.200], colour: [0.95, 0.95, 0.95], mass: 0.50}
  - {name: cup,           kind: utensil, graspable: true,  shape: hollow_cylinder, size: [0.080, 0.080, 0.095], colour: [0.10, 0.30, 0.90], mass: 0.15}
  - {name: cereal,        kind: food,    graspable: true,  shape: box,             size: [0.070, 0.160, 0.240], colour: [0.90, 0.35, 0.10], mass: 0.40}
  - {name: bowl,          kind: utensil, graspable: false, shape: hollow_cylinder, size: [0.150, 0.150, 0.065], colour: [0.00, 0.60, 0.60], mass: 0.25}
  - {name: spoon,         kind: utensil, graspable: false, shape: box,             size: [0.160, 0.030, 0.012], colour: [0.70, 0.70, 0.75], mass: 0.03}
  - {name: apple,         kind: food,    graspable: true,  shape: sphere,          size: [0.075, 0.075, 0.075], colour: [0.80, 0.05, 0.05], mass: 0.18}
  - {name: orange,        kind: food,    graspable: true,  shape: sphere,          size: [0.080, 0.080, 0.080], colour: [1.00, 0.55, 0.00], mass: 0.20}
  - {name: honey,         kind: food,    graspable: true,  shape: cylinder,        size: [0.060, 0.060, 0.120], colour: [0.85, 0.62, 0.10], mass: 0.35}
  - {name: banana,        kind: food,    graspable: false, shape: capsule,         size: [0.190, 0.040, 0.040], colour: [1.00, 0.90, 0.10], mass: 0.12}
  - {name: bread,         kind: food,    graspable: true,  shape: box,             size: [0.090, 0.120, 0.100], colour: [0.82, 0.65, 0.40], mass: 0.30}
  - {name: butter,        kind: food,    graspable: true,  shape: box,             size: [0.060, 0.110, 0.045], colour: [1.00, 0.96, 0.60], mass: 0.25}
  - {name: jam,           kind: food,    graspable: true,  shape: cylinder,        size: [0.070, 0.070, 0.090], colour: [0.50, 0.00, 0.20], mass: 0.35}
  - {name: peanut_butter, kind: food,    graspable: true,  shape: cylinder,        size: [0.080, 0.080, 0.100], colour: [0.55, 0.35, 0.15], mass: 0.40}
  - {name: yogurt,        kind: food,    graspable: true,  shape: cylinder,        size: [0.070, 0.070, 0.080], colour: [1.00, 0.70, 0.80], mass: 0.15}
  - {name: granola,       kind: food,    graspable: true,  shape: box,             size: [0.060, 0.140, 0.210], colour: [0.60, 0.55, 0.20], mass: 0.35}
  - {name: juice,         kind: food,    graspable: true,  shape: box,             size: [0.070, 0.070, 0.230], colour: [0.20, 0.70, 0.20], mass: 0.60}
  - {name: coffee,        kind: food,    graspable: true,  shape: cylinder,        size: [0.085, 0.085, 0.130], colour: [0.30, 0.18, 0.10], mass: 0.30}
  - {name: cheese,        kind: food,    graspable: true,  shape: box,             size: [0.070, 0.100, 0.050], colour: [1.00, 0.80, 0.20], mass: 0.20}
  - {name: berries,       kind: food,    graspable: true,  shape: box,             size: [0.080, 0.110, 0.055], colour: [0.40, 0.10, 0.60], mass: 0.15}
  - {name: tea,           kind: food,    graspable: true,  shape: box,             size: [0.065, 0.080, 0.110], colour: [0.10, 0.40, 0.20], mass: 0.10}
  - {name: plate,         kind: utensil, graspable: false, shape: cylinder,        size: [0.220, 0.220, 0.020], colour: [0.92, 0.90, 0.85], mass: 0.40}
  - {name: knife,         kind: utensil, graspable: false, shape: box,             size: [0.200, 0.020, 0.010], colour: [0.40, 0.40, 0.45], mass: 0.04}
  - {name: fork,          kind: utensil, graspable: false, shape: box,             size: [0.180, 0.025, 0.012], colour: [0.85, 0.85, 0.88], mass: 0.04}
  - {name: glass,         kind: utensil, graspable: true,  shape: hollow_cylinder, size: [0.070, 0.070, 0.120], colour: [0.70, 0.90, 0.95], mass: 0.20}
  - {name: mug,           kind: utensil, graspable: true,  shape: hollow_cylinder, size: [0.085, 0.085, 0.100], colour: [0.70, 0.10, 0.10], mass: 0.30}

# The household: three kitchen tables holding the catalog objects and a dining
# table with place slots.  Frames: world x east, y north, z up, metres, yaw in
# radians.  A table's `at` positions are in the table's own frame (origin at
# the centre of its top, x along its first size axis).  `approach` is where the
# robot's base stands to work at the table, facing it.
schema_version: 1
room: {size: [8.0, 6.0]}            # walls bound [-4, 4] x [-3, 3]
robot: {start: [0.0, 0.0, 0.0]}
tables:
  - name: kitchen-1
    role: kitchen
    center: [3.0, -1.8]
    size: [0.6, 1.2, 0.75]
    yaw: 0.0
    approach: [2.05, -1.8, 0.0]
  - name: kitchen-2
    role: kitchen
    center: [3.0, 0.0]
    size: [0.6, 1.2, 0.75]
    yaw: 0.0
    approach: [2.05, 0.0, 0.0]
  - name: kitchen-3
    role: kitchen
    center: [3.0, 1.8]
    size: [0.6, 1.2, 0.75]
    yaw: 0.0
    approach: [2.05, 1.8, 0.0]
  - name: dining
    role: dining
    center: [-2.5, 0.0]
    size: [0.8, 1.4, 0.75]
    yaw: 0.0
    approach: [-1.55, 0.0, 3.14159265]
    # place slots, nearest the robot's side (+x) first
    slots:
      - [0.18, -0.50]
      - [0.18, -0.25]
      - [0.18, 0.00]
      - [0.18, 0.25]
      - [0.18, 0.50]
      - [-0.12, -0.375]
      - [-0.12, -0.125]
      - [-0.12, 0.125]
      - [-0.12, 0.375]
objects:
  # kitchen-1: drinks
  milk:          {table: kitchen-1, at: [-0.12, -0.44]}
  cup:           {table: kitchen-1, at: [-0.12, -0.22]}
  juice:         {table: kitchen-1, at: [-0.12, 0.00]}
  glass:         {table: kitchen-1, at: [-0.12, 0.22]}
  honey:         {table: kitchen-1, at: [-0.12, 0.44]}
  coffee:        {table: kitchen-1, at: [0.14, -0.33]}
  mug:           {table: kitchen-1, at: [0.14, -0.11]}
  tea:           {table: kitchen-1, at: [0.14, 0.11]}
  # kitchen-2: cereal and fruit
  cereal:        {table: kitchen-2, at: [-0.12, -0.44]}
  apple:         {table: kitchen-2, at: [-0.12, -0.22]}
  orange:        {table: kitchen-2, at: [-0.12, 0.00]}
  yogurt:        {table: kitchen-2, at: [-0.12, 0.22]}
  granola:       {table: kitchen-2, at: [-0.12, 0.44]}
  bowl:          {table: kitchen-2, at: [0.14, -0.33]}
  spoon:         {table: kitchen-2, at: [0.14, -0.11]}
  banana:        {table: kitchen-2, at: [0.14, 0.11]}
  berries:       {table: kitchen-2, at: [0.14, 0.33]}
  # kitchen-3: bread and spreads
  bread:         {table: kitchen-3, at: [-0.12, -0.44]}
  butter:        {table: kitchen-3, at: [-0.12, -0.22]}
  jam:           {table: kitchen-3, at: [-0.12, 0.00]}
  peanut_butter: {table: kitchen-3, at: [-0.12, 0.22]}
  cheese:        {table: kitchen-3, at: [-0.12, 0.44]}
  plate:         {table: kitchen-3, at: [0.14, -0.30]}
  knife:         {table: kitchen-3, at: [0.14, 0.00]}
  fork:          {table: kitchen-3, at: [0.14, 0.20]}

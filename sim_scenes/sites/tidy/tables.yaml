# The tidy household's site, made by: python -m breakfast_cli.world.survey --household tidy OUT
# The map is the floor plan at 5 cm (no mapping run yet); the tables are marked by a person with the
# error stated under marking_error (breakfast_cli/world/survey.py).
marking_error:
  centre_sigma_m: 0.03
  size_sigma_m: 0.03
  height_sigma_m: 0.02
  yaw_sigma_deg: 2.0
  work_pose_sigma:
  - 0.05
  - 0.05
  - 3.0
dock:
- 0.0121
- 0.0293
- 0.0024
tables:
- name: kitchen-1
  role: kitchen
  center:
  - 3.0125
  - -1.7837
  size:
  - 0.5628
  - 1.2599
  - 0.7483
  yaw: 0.02622
  approach:
  - 2.0895
  - -1.844
  - 0.0505
  holds:
  - milk
  - cup
  - juice
  - glass
  - honey
  - coffee
  - mug
  - tea
- name: kitchen-2
  role: kitchen
  center:
  - 3.0486
  - -0.0027
  size:
  - 0.5949
  - 1.1831
  - 0.7602
  yaw: -0.00855
  approach:
  - 2.0577
  - 0.0349
  - 0.1207
  holds:
  - cereal
  - apple
  - orange
  - yogurt
  - granola
  - bowl
  - spoon
  - banana
  - berries
- name: kitchen-3
  role: kitchen
  center:
  - 2.9447
  - 1.7912
  size:
  - 0.5951
  - 1.2556
  - 0.7679
  yaw: -0.02487
  approach:
  - 1.9588
  - 1.844
  - 0.0493
  holds:
  - bread
  - butter
  - jam
  - peanut_butter
  - cheese
  - plate
  - knife
  - fork
- name: dining
  role: dining
  center:
  - -2.4694
  - 0.011
  size:
  - 0.777
  - 1.4034
  - 0.7551
  yaw: 0.03543
  approach:
  - -1.5629
  - 0.0051
  - 3.1781
  slots:
  - - 0.18
    - -0.5
  - - 0.18
    - -0.25
  - - 0.18
    - 0.0
  - - 0.18
    - 0.25
  - - 0.18
    - 0.5
  - - -0.12
    - -0.375
  - - -0.12
    - -0.125
  - - -0.12
    - 0.125
  - - -0.12
    - 0.375

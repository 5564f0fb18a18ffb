# The cluttered household's site, made by: python -m breakfast_cli.world.survey --household cluttered OUT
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
- -0.0296
- 0.0095
- 0.0334
tables:
- name: kitchen-1
  role: kitchen
  center:
  - 3.0272
  - -1.8166
  size:
  - 0.5871
  - 1.2017
  - 0.7693
  yaw: 0.03997
  approach:
  - 2.0873
  - -1.7541
  - 0.0821
  holds:
  - milk
  - juice
  - cup
  - glass
  - tea
  - mug
  - coffee
  - honey
  - jam
- name: kitchen-2
  role: kitchen
  center:
  - 3.0192
  - 0.0158
  size:
  - 0.6196
  - 1.1931
  - 0.7587
  yaw: 0.06221
  approach:
  - 1.9952
  - -0.0452
  - -0.102
  holds:
  - cereal
  - apple
  - orange
  - yogurt
  - granola
  - berries
  - spoon
  - bowl
  - banana
- name: kitchen-3
  role: kitchen
  center:
  - 2.9822
  - 1.8174
  size:
  - 0.5999
  - 1.2246
  - 0.7431
  yaw: -0.03865
  approach:
  - 2.0759
  - 1.7406
  - -0.069
  holds:
  - bread
  - butter
  - peanut_butter
  - cheese
  - plate
  - knife
  - fork
- name: dining
  role: dining
  center:
  - -2.5381
  - -0.0422
  size:
  - 0.7807
  - 1.4213
  - 0.7588
  yaw: -0.02177
  approach:
  - -1.6387
  - -0.004
  - 3.1247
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

# The tidy household's tables, marked by: python -m breakfast_cli.world.survey --household tidy --tables-only OUT
# on the robot's own map (breakfast map --sim), where that map draws them; the person's error is
# stated under marking_error (breakfast_cli/world/survey.py).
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
- 0.011
- 0.0192
- 0.0103
tables:
- name: kitchen-1
  role: kitchen
  center:
  - 3.0258
  - -1.7698
  size:
  - 0.5628
  - 1.2599
  - 0.7483
  yaw: 0.03418
  approach:
  - 2.1027
  - -1.8377
  - 0.0585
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
  - 3.0475
  - 0.0112
  size:
  - 0.5949
  - 1.1831
  - 0.7602
  yaw: -0.00059
  approach:
  - 2.0566
  - 0.0412
  - 0.1287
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
  - 2.9292
  - 1.805
  size:
  - 0.5951
  - 1.2556
  - 0.7679
  yaw: -0.0169
  approach:
  - 1.9434
  - 1.8503
  - 0.0573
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
  - -2.4704
  - -0.0189
  size:
  - 0.777
  - 1.4034
  - 0.7551
  yaw: 0.0434
  approach:
  - -1.5638
  - -0.0172
  - 3.1861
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

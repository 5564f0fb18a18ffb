# The cluttered household's tables, marked by: python -m breakfast_cli.world.survey --household cluttered --tables-only OUT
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
- -0.0307
- -0.0005
- 0.0414
tables:
- name: kitchen-1
  role: kitchen
  center:
  - 3.0404
  - -1.8026
  size:
  - 0.5871
  - 1.2017
  - 0.7693
  yaw: 0.04793
  approach:
  - 2.1005
  - -1.7478
  - 0.0901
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
  - 3.0181
  - 0.0297
  size:
  - 0.6196
  - 1.1931
  - 0.7587
  yaw: 0.07017
  approach:
  - 1.9941
  - -0.0389
  - -0.094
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
  - 2.9668
  - 1.8312
  size:
  - 0.5999
  - 1.2246
  - 0.7431
  yaw: -0.03068
  approach:
  - 2.0604
  - 1.7469
  - -0.0611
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
  - -2.539
  - -0.0722
  size:
  - 0.7807
  - 1.4213
  - 0.7588
  yaw: -0.0138
  approach:
  - -1.6397
  - -0.0264
  - 3.1326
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

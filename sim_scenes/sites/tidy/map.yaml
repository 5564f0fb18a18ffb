# The tidy household's map from the robot's own mapping run, made by:
#   breakfast map --sim --household tidy --seed 0 --robot-seed 0 --out sim_scenes/sites/tidy
image: map.pgm
resolution: 0.05
origin:
- -4.65
- -3.65
- 0.0
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
source: mapping run

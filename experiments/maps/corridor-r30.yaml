# the paper's generated corridor building (seed 1) turned by 30 deg; made by scripts/make-floorplans.py
image: corridor-r30.png
resolution: 0.05
origin: [1.500, -17.677, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary

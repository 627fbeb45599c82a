# the paper's generated corridor building (seed 1) turned by 0 deg; made by scripts/make-floorplans.py
image: corridor-r00.png
resolution: 0.05
origin: [0.000, -39.000, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary

# the paper's generated mixed building (seed 1) turned by 45 deg; made by scripts/make-floorplans.py
image: mixed-r45.png
resolution: 0.05
origin: [4.243, -16.971, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary

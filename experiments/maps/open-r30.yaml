# the paper's generated open building (seed 1) turned by 30 deg; made by scripts/make-floorplans.py
image: open-r30.png
resolution: 0.05
origin: [2.598, -16.687, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary

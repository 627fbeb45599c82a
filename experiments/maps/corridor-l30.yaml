# an L of two 2.4 m corridors (30 m, a right turn, 20 m) turned by 30 deg; made by scripts/make-floorplans.py
image: corridor-l30.png
resolution: 0.05
origin: [-0.675, -2.996, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary

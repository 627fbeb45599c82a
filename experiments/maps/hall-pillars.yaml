# a 30 m x 20 m hall with 12 pillars at random angles (seed 22); made by scripts/make-floorplans.py
image: hall-pillars.png
resolution: 0.05
origin: [-0.075, -0.075, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary

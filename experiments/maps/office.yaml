# an office floor: 19 rooms and their doors round a 2.4 m corridor loop, 36 m x 24 m; made by scripts/make-floorplans.py
image: office.png
resolution: 0.05
origin: [-0.075, -0.075, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary

# ROS map_server description of the reconstructed arena of "Time-Efficient A* Algorithm for
# Robot Path Planning" (see README.md). 500 x 500 px, 0.2 world units per pixel.
image: paper-arena.png
resolution: 0.2
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
# Our extension: plan on a 100 x 100 grid of 1-unit (5 px) cells; a cell is blocked if any of
# its 25 pixels is black.
cell_size: 1.0

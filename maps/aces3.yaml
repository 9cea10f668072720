# Made by `soda map import` from aces-corrected.log.gz:
# a cell is occupied when hit at least 2 times and in at least 25 % of the beams that reached it.
image: aces3.pgm
resolution: 0.1
origin: [-26.800, -47.900, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary

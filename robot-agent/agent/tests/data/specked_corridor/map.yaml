image: map.pgm
resolution: 0.4
origin: [1.704, 7.523, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
start: [31.104, 16.923]

model_points: &m [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]
image_points: *m
? [1, 2]
: 3

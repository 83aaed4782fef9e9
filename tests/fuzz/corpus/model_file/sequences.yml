# hand-written, no header
model_points:
  - [0, 0, 0]
  - [0.1, 0, 0]
  - [0, 0.1, 0]
  - [0, 0, 0.1]
image_points: [[320, 240], [380, 240], [320, 300], [330, 250]]
focal_length: 5.76e2
principal_point: [ 319.5, 239.5 ]
image_size: [ 640, 480 ]
edge_m: 0.1

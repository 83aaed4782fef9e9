%YAML 1.1
---
model_points: !!opencv-matrix
  rows: 4
  cols: 1
  dt: "3f"
  data: [0, 0, 0, .1, 0, 0, 0, .1, 0, 0, 0, +.1]
image_points: !!opencv-matrix {rows: 4, cols: 2, dt: i, data: [320, 240, 380, 240, 320, 300, 330, 250]}
principal_point: [319.5, 239.5]
image_size: [640, 480]
...

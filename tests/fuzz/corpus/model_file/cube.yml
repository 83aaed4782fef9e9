%YAML:1.0
---
model_points: !!opencv-matrix
   rows: 4
   cols: 3
   dt: d
   data: [ 0.05, 0.05, 0.05, -0.05, 0.05, 0.05, 0.05, -0.05, 0.05, 0.05, 0.05, -0.05 ]
image_points: !!opencv-matrix
   rows: 4
   cols: 2
   dt: d
   data: [ 400, 300, 240, 300, 400, 180, 420, 320 ]
focal_length: 576
principal_point: [ 319.5, 239.5 ]

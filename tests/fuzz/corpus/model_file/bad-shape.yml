%YAML:1.0
model_points: [1, 2]

---
model_points: [[0, 0, 0], [1, 0, .nan], [0, 1, 0], [0, 0, -.Inf]]
image_points: ~
---
"a": {"b": 1, "b": 2}

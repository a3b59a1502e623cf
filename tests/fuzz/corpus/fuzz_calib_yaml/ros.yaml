image_width: 640
image_height: 480
camera_name: camera
camera_matrix:
  rows: 3
  cols: 3
  data: [1283.1581888007227, 0, 322.12564082268648, 0, 1283.6630562767921, 242.26032554249008, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.090626149027265276, 0.36406005477544984, 2.2753570078665003e-05, -7.3873536687424878e-05, -4.3625827709907199]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [1283.1581888007227, 0, 322.12564082268648, 0, 0, 1283.6630562767921, 242.26032554249008, 0, 0, 0, 1, 0]

%YAML:1.0
---
# zoomcal calibration target: world coordinates in mm
kind: cube
spacing_mm: 60.
line_width_mm: 2.
size_mm: 100.
points:
   - { id:XY_1_1, X:50., Y:50., Z:0. }
   - { id:YZ_2_1, X:0., :50., Y:0., Z:50. }

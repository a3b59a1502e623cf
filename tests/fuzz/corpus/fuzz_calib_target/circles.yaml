%YAML:1.0
---
# zoomcal calibration target: world coordinates in mm
kind: circles
rows: 2
cols: 2
spacing_mm: 20.
circle_radius_mm: 6.
points:
   - { id:"0_0", X:0., Y:0., Z:0. }
   - { id:"0_1", X:20., Y:0., Z:0. }
   - { id:"1_0", X:0., Y:20., Z:0. }
   - { id:"1_1", X:20., Y:20., Z:0. }

%YAML:1.0
---
# zoomcal calibration target: world coordinates in mm
kind: grid
rows: 3
cols: 3
spacing_mm: 20.
line_width_mm: 2.
dot_radius_mm: 5.
points:
   - { id:"0_0", X:0., Y:0., Z:0. }
   - { id:"0_1", X:20., Y:0., Z:0. }
   - { id:"0_2", X:40., Y:0., Z:0. }
   - { id:"1_0", X:0., Y:20., Z:0. }
   - { id:"1_1", X:20., Y:20., Z:0. }
   - { id:"1_2", X:40., Y:20., Z:0. }
   - { id:"2_0", X:0., Y:40., Z:0. }
   - { id:"2_1", X:20., Y:40., Z:0. }
   - { id:"2_2", X:40., Y:40., Z:0. }

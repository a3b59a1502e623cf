%YAML:1.0
---
# zoomcal calibration target: world coordinates in mm
kind: acircles
rows: 3
cols: 2
spacing_mm: 20.
circle_radius_mm: 7.
points:
   - { id:"0_0", X:0., Y:0., Z:0. }
   - { id:"0_1", X:40., Y:0., Z:0. }
   - { id:"1_0", X:20., Y:20., Z:0. }
   - { id:"1_1", X:60., Y:20., Z:0. }
   - { id:"2_0", X:0., Y:40., Z:0. }
   - { id:"2_1", X:40., Y:40., Z:0. }

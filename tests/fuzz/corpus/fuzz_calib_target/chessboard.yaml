%YAML:1.0
---
# zoomcal calibration target: world coordinates in mm
kind: chessboard
rows: 2
cols: 3
spacing_mm: 20.
points:
   - { id:"0_0", X:0., Y:0., Z:0. }
   - { id:"0_1", X:20., Y:0., Z:0. }
   - { id:"0_2", X:40., Y:0., Z:0. }
   - { id:"1_0", X:0., Y:20., Z:0. }
   - { id:"1_1", X:20., Y:20., Z:0. }
   - { id:"1_2", X:40., Y:20., Z:0. }

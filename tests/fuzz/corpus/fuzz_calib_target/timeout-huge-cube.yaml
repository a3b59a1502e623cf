%YAML:1.p
---
# zooidnate… in mm
kind: cube
spacing_mm: 12.
line_width_mm: 2.
size_mm: 9403.
points:
   - { Z:. }
   - { id:ZX_11:0., Z:502. }

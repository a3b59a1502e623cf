%YAML:1.0
---
kind: grid
rows: 3
cols: 3
spacing_mm: 10
points:
  - { id: "0_0", X: a, Y: 0, Z: 0 }

kind: grid
rows: 99999999999
cols: 3
spacing_mm: 1e308

%YAML:1.0
---
kind: [1, 2

# Sect. 3.2.4: 10 % entrained air by volume (at atmospheric pressure).
extends: ../thesis_monotube.yaml
name: thesis_monotube_air_10pct
fluid:
  entrained_air_fraction: 0.10

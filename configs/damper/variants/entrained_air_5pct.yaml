# Sect. 3.2.4: 5 % entrained air by volume (at atmospheric pressure).
extends: ../thesis_monotube.yaml
name: thesis_monotube_air_5pct
fluid:
  entrained_air_fraction: 0.05

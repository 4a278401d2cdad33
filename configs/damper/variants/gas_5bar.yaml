# Sect. 3.2.6: nitrogen charged to 5 bar instead of 20 bar.
extends: ../thesis_monotube.yaml
name: thesis_monotube_gas_5bar
gas:
  pressure_pa: 5.0e5

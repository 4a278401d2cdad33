# Sect. 3.2.5: check-valve preload reduced to zero in both directions.
extends: ../thesis_monotube.yaml
name: thesis_monotube_no_check_preload
rebound_port:
  check_valve_preload_pa: 0.0
compression_port:
  check_valve_preload_pa: 0.0

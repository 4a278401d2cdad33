# Sect. 3.2.7: floating-piston static and dynamic friction doubled.
extends: ../thesis_monotube.yaml
name: thesis_monotube_double_fp_friction
floating_piston:
  static_friction_n: 110.0
  dynamic_friction_n: 100.0
  viscous_friction_nspm: 300.0   # the doubled friction falls twice as steeply: 250 N s/m still chatters (docs/model.md)

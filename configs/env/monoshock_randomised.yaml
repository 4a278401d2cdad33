# MonoShock-v0 with domain randomisation: each reset draws its car around the configured one
# (EnvConfig.randomisation; shockenv.envs.cars says what each factor changes). These are the
# training ranges of the held-out car suite (scripts/make_suites.py TRAINING_RANGES): its test
# cars (configs/benchmark/heldout_cars.yaml) lie at or beyond their edges.
# gymnasium.make("MonoShock-v0", config="configs/env/monoshock_randomised.yaml")
extends: monoshock_default.yaml
randomisation:
  sprung_mass: [0.8, 1.2]             # x 300 kg: 240..360 kg, uniform (payload; ride height kept)
  tyre_stiffness: [0.9, 1.1]          # x 200 kN/m, uniform (inflation)
  gas_charge: [0.75, 1.0]             # x 20 bar, uniform (a charge that has leaked)
  valve_wear: [0.85, 1.1]             # w, log-uniform: blow-off x w, bleed area x 1/w
  entrained_air_fraction: [0.0, 0.02] # absolute, uniform

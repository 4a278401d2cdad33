# MonoShock-v0 with every default spelled out (identical to EnvConfig()).
# gymnasium.make("MonoShock-v0", config="configs/env/monoshock_default.yaml")
fidelity: full                  # full (8 damper states) | reduced (4, quasi-static valves)
vehicle: thesis_corner          # a name in configs/vehicle/ or a YAML path
damper: thesis_monotube         # a name in configs/damper/ or a YAML path
control_rate_hz: 200.0          # production controllers update every 1-25 ms (docs/references.md)
physics_step_s: 2.5e-4          # 20 ROS2 substeps per control step
solver_mode: adaptive           # adaptive (error-controlled ROS2 within each physics step) | fixed (one step)
solver_rtol: 2.0e-2             # relative tolerance of the adaptive mode (1e-6 .. 2e-2)
solver_jacobian_reuse: 0        # adaptive steps that may reuse one factorised Jacobian (0 .. 64; 0: fresh each step)
episode_duration_s: 10.0        # 2000 steps; episodes only truncate

road:                           # drawn at every reset from the env's seeded generator
  classes: [A, B, C, D]         # ISO 8608 classes
  class_weights: [0.15, 0.35, 0.35, 0.15]
  speed_range_mps: [10.0, 30.0]
  n_min_cycles_per_m: 0.011
  n_max_cycles_per_m: 10.0      # tyre enveloping
  events_per_km: 0.0            # speed humps, potholes, steps on top (Poisson mean; 0: none)

action:                         # Box(-1, 1): -1 soft, +1 firm
  mode: both                    # preload (blow-off pressure) | bleed (bleed area) | both
  channels: shared              # shared (one valve command) | separate (rebound, compression)
  blow_off_range_pa: [2.0e4, 4.0e5]          # soft, firm; nominal 2e5 inside
  bleed_area_range_m2: [3.0e-5, 3.0e-6]      # soft, firm: ~5x and ~0.5x the nominal 5.78e-6
  time_constant_firming_s: 0.010             # valve response ~5-10 ms (docs/references.md)
  time_constant_softening_s: 0.010
  rate_limit_per_s: 200.0                    # normalised units per second

observation:
  mode: full                    # full | sensors
  sensor_pressures: false
  accel_noise_std_mps2: 0.0
  height_noise_std_m: 0.0
  pressure_noise_std_pa: 0.0
  delay_steps: 0
  preview_distances_m: []          # road heights ahead of the tyre (MonoShockPreview-v0: 0.5..5 m)
  preview_noise_std_m: 0.0          # white noise on each preview row

reward:                         # r = -(sum of weight * term), terms in info["reward_<term>"]
  comfort: 1.0
  road_holding: 0.5
  travel: 1.0
  action_rate: 0.01
  comfort_weighting: wk         # ISO 2631-1 Wk | none
  comfort_scale_mps2: 1.0
  travel_scale_m: 0.01
  normalise_by: none            # none | road_intensity (Gd(n0) v vs class C, 20 m/s) | passive (ratios to the passive damper on the same road)

randomisation:                  # domain randomisation: a car drawn at each reset (null: as configured, no draw)
  sprung_mass: null             # [low, high] factor on the sprung mass, uniform (e.g. [0.7, 1.3])
  tyre_stiffness: null          # factor on the tyre stiffness, uniform
  gas_charge: null              # factor on the gas charge pressure, uniform
  valve_wear: null              # w, log-uniform: blow-off pressures x w, bleed areas x 1/w (w < 1 worn)
  entrained_air_fraction: null  # absolute air fraction of the oil, uniform (e.g. [0.0, 0.05])

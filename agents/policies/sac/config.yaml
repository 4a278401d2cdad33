# resolved training configuration, written by scripts/train.py on 2026-12-24 18:29
train:
  algo: sac
  total_timesteps: 400000
  n_envs: 8
  seed: 0
  policy: MlpPolicy
  normalize:
    enabled: true
    norm_obs: true
    norm_reward: false
    clip_obs: 10.0
    clip_reward: 10.0
  env_kwargs:
    fidelity: reduced
    obs_mode: sensors
    reward_weights:
      road_holding: 0.2
    randomisation:
      sprung_mass:
      - 0.8
      - 1.2
      tyre_stiffness:
      - 0.9
      - 1.1
      gas_charge:
      - 0.75
      - 1.0
      valve_wear:
      - 0.85
      - 1.1
      entrained_air_fraction:
      - 0.0
      - 0.02
    overrides:
    - observation.sensor_estimates=true
    - observation.sensor_wk=true
    - observation.sensor_previous=true
    - observation.sensor_speed=true
    - observation.sensor_valves=true
    - reward.normalise_by=passive
    - reward.relative_to_passive=true
    - road.events_per_km=5.0
    - road.class_weights=[0.25, 0.25, 0.25, 0.25]
  hyperparams:
    learning_rate: 3.0e-05
    buffer_size: 1000000
    learning_starts: 1000
    batch_size: 256
    tau: 0.005
    gamma: 0.99
    train_freq: 1
    gradient_steps: 1
    ent_coef: 0.001
    policy_kwargs: dict(net_arch=[64, 64])
  run:
    eval_freq: 40000
    checkpoint_freq: 200000
    eval_scenarios:
    - speed_mps: 30.0
      road_class: A
      road_seed: 1
      name: iso_A_30mps_s1
      kind: iso8608
    - speed_mps: 30.0
      road_class: B
      road_seed: 1
      name: iso_B_30mps_s1
      kind: iso8608
    - speed_mps: 20.0
      road_class: C
      road_seed: 1
      name: iso_C_20mps_s1
      kind: iso8608
    - speed_mps: 10.0
      road_class: D
      road_seed: 1
      name: iso_D_10mps_s1
      kind: iso8608
    baselines:
    - passive_nominal
    - skyhook
    numba_threads: 1
    torch_threads: 1
    device: cpu
    progress_bar: true
    verbose: 0
    warm_start_controller: oracle
    warm_start_episodes: 64
    warm_start_epochs: 50
    warm_start_action_noise: 0.2
    warm_start_td_steps: 20000
    warm_start_bc_weight: 1.0
    residual_controller: ''
    residual_scale: 0.5
    keep_checkpoint: best
env:
  fidelity: reduced
  vehicle:
    name: thesis_corner
    source: 'assumed: a light passenger-car corner matched to the thesis damper (docs/references.md)'
    sprung_mass_kg: 300.0
    unsprung_mass_kg: 45.0
    spring_rate_npm: 22000.0
    tyre_stiffness_npm: 200000.0
    tyre_damping_nspm: 100.0
    bump_stops:
      compression_clearance_m: 0.07
      rebound_clearance_m: 0.08
      linear_rate_npm: 30000.0
      cubic_rate_npm3: 300000000.0
    gravity_mps2: 9.81
  damper:
    name: thesis_monotube
    source: thesis Table 3.2, Sect. 2.9 and App. B; remaining values assumed (docs/model.md)
    tube:
      inner_diameter_m: 0.036
      outer_diameter_m: 0.04
      youngs_modulus_pa: 206000000000.0
      poisson_ratio: 0.3
      rod_diameter_m: 0.0115
    fluid:
      density_kgpm3: 870.0
      bulk_modulus_pa: 1520000000.0
      viscosity_pas: 0.013
      vapour_pressure_pa: 0.0
      entrained_air_fraction: 0.0
      air_polytropic_index: 1.4
      continuity: mass
      temperature_c: null
      kinematic_viscosity_40c_cst: 15.0
      kinematic_viscosity_100c_cst: 5.5
    chambers:
      rod_side_volume_m3: 0.000324
      head_side_volume_m3: 0.000388
    piston:
      length_m: 0.012
      radial_gap_m: 2.0e-05
    rebound_port:
      count: 4
      diameter_m: 0.004
      length_to_diameter: 1.45
      check_valve_preload_pa: 50000.0
      inlet: sharp
    compression_port:
      count: 4
      diameter_m: 0.004
      length_to_diameter: 1.45
      check_valve_preload_pa: 50000.0
      inlet: sharp
    rebound_valve:
      bleed_slot_count: 8
      bleed_slot_area_m2: 7.22e-07
      bleed_hydraulic_diameter_m: 0.000535
      bleed_shape: slit
      blow_off_pressure_pa: 200000.0
      effective_area_m2: 0.000323
      disk_radius_m: 0.0101
      compliance_open_mpn: 9.83e-08
      compliance_closed_mpn: 1.94e-08
      edge_to_load_compliance_ratio: 3.0
      discharge_coefficient: 0.611
      laminar_coefficient_round: 0.2
      laminar_coefficient_slit: 0.157
    compression_valve:
      bleed_slot_count: 8
      bleed_slot_area_m2: 7.22e-07
      bleed_hydraulic_diameter_m: 0.000535
      bleed_shape: slit
      blow_off_pressure_pa: 200000.0
      effective_area_m2: 0.000323
      disk_radius_m: 0.0101
      compliance_open_mpn: 9.83e-08
      compliance_closed_mpn: 1.94e-08
      edge_to_load_compliance_ratio: 3.0
      discharge_coefficient: 0.611
      laminar_coefficient_round: 0.2
      laminar_coefficient_slit: 0.157
    gas:
      pressure_pa: 2000000.0
      volume_m3: 5.0e-05
      ratio_of_specific_heats: 1.4
    floating_piston:
      mass_kg: 0.08
      static_friction_n: 55.0
      dynamic_friction_n: 50.0
      friction_decay_speed_mps: 0.05
      viscous_friction_nspm: 100.0
    rod_seal:
      coulomb_friction_n: 0.0
      viscous_friction_nspm: 0.0
      smoothing_speed_mps: 0.005
    mount:
      stiffness_npm: null
      damping_nspm: 100.0
    thermal:
      heat_capacity_jpk: null
      conductance_wpk: 2.0
      ambient_temperature_c: 20.0
    atmospheric_pressure_pa: 101325.0
    gravity_mps2: 9.81
  road:
    classes:
    - A
    - B
    - C
    - D
    class_weights:
    - 0.25
    - 0.25
    - 0.25
    - 0.25
    speed_range_mps:
    - 10.0
    - 30.0
    n_min_cycles_per_m: 0.011
    n_max_cycles_per_m: 10.0
    events_per_km: 5.0
  action:
    mode: both
    channels: shared
    blow_off_range_pa:
    - 20000.0
    - 400000.0
    bleed_area_range_m2:
    - 3.0e-05
    - 3.0e-06
    ranges: auto
    blow_off_scale_range:
    - 0.1
    - 2.0
    bleed_scale_range:
    - 5.0
    - 0.5
    time_constant_firming_s: 0.01
    time_constant_softening_s: 0.01
    rate_limit_per_s: 200.0
  observation:
    mode: sensors
    sensor_pressures: false
    sensor_valves: true
    sensor_estimates: true
    sensor_speed: true
    sensor_wk: true
    sensor_previous: true
    accel_noise_std_mps2: 0.0
    height_noise_std_m: 0.0
    pressure_noise_std_pa: 0.0
    delay_steps: 0
    preview_distances_m: []
    preview_noise_std_m: 0.0
  reward:
    comfort: 1.0
    road_holding: 0.2
    travel: 1.0
    action_rate: 0.01
    comfort_weighting: wk
    comfort_scale_mps2: 1.0
    travel_scale_m: 0.01
    normalise_by: passive
    relative_to_passive: true
  randomisation:
    sprung_mass:
    - 0.8
    - 1.2
    tyre_stiffness:
    - 0.9
    - 1.1
    gas_charge:
    - 0.75
    - 1.0
    valve_wear:
    - 0.85
    - 1.1
    entrained_air_fraction:
    - 0.0
    - 0.02
  control_rate_hz: 200.0
  physics_step_s: 0.00025
  solver_mode: adaptive
  solver_rtol: 0.02
  episode_duration_s: 10.0

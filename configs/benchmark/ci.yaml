# Controller benchmark, reduced suite for CI: short scenarios of every split, one of each kind that
# the plots need (ISO roads for the Pareto plane, a speed hump for the time traces, a swept sine for
# the transmissibility). Road seeds follow scripts/make_suites.py's ranges (tuning 10000..,
# validation 20000.., test 30000..): no seed is shared between splits.
name: ci
description: short CI suite (ISO roads of each split, speed hump, pothole, short sweep)
scenarios:
  - {name: iso_D_10mps_r10900, split: tuning, kind: iso8608, road_class: D, speed_mps: 10.0, road_seed: 10900, duration_s: 2.0}
  - {name: iso_C_20mps_r20700, split: validation, kind: iso8608, road_class: C, speed_mps: 20.0, road_seed: 20700, duration_s: 2.0}
  - {name: iso_C_20mps_r30700, split: test, kind: iso8608, road_class: C, speed_mps: 20.0, road_seed: 30700, duration_s: 2.0}
  - {name: iso_B_30mps_r30500, split: test, kind: iso8608, road_class: B, speed_mps: 30.0, road_seed: 30500, duration_s: 2.0}
  - name: hump_30kmh
    split: test
    kind: speed_hump
    speed_mps: 8.333
    lead_in_m: 4.0
    duration_s: 2.5
  - name: pothole_50kmh
    split: validation
    kind: pothole
    speed_mps: 13.889
    lead_in_m: 7.0
    depth_m: 0.05
    length_m: 0.8
    edge: smooth
    edge_length_m: 0.15
    duration_s: 1.5
  - name: sweep_short
    split: tuning
    kind: swept_sine
    speed_mps: 20.0
    lead_in_m: 10.0
    amplitude_m: 0.005
    f_start_hz: 1.0
    f_end_hz: 20.0
    sweep_duration_s: 6.0
    duration_s: 6.5

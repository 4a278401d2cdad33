# Controller benchmark, reduced suite for CI: four short scenarios, one of each kind that the
# plots need (a speed hump for the time traces, a swept sine for the transmissibility).
name: ci
description: short CI suite (ISO C road, speed hump, pothole, short sweep)
scenarios:
  - {name: iso_C_20mps_s1, split: tuning, kind: iso8608, road_class: C, speed_mps: 20.0, road_seed: 1, duration_s: 2.0}
  - name: hump_30kmh
    split: heldout
    kind: speed_hump
    speed_mps: 8.333
    lead_in_m: 4.0
    duration_s: 2.5
  - name: pothole_50kmh
    split: heldout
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

# Controller benchmark v1 (the suite of shockenv <= 0.x, kept to reproduce earlier records such as
# the first shipped PPO's, `git show 18479bf:agents/policies/ppo/benchmark/summary.md`; its
# "heldout" split is called "test" here). One road realisation per
# split: do not report from it, use `full`. Original header:
#
# tuning: the roads gains may be tuned on (ISO 8608 A-D at 10, 20, 30 m/s, road seed 1, as
#   scripts/tune_baselines.py uses) and one of each event.
# heldout (now test): evaluation only: the same classes and speeds on road seed 2, other seeds at other
#   speeds, the events at other speeds or signs, and a constant-velocity sweep.
# Events sit behind a flat lead-in so the car starts at rest; duration_s covers the event and
# the settling after it. Units: SI (m, m/s, s, Hz). 30 km/h = 8.333 m/s, 50 km/h = 13.889 m/s.
name: v1
description: ISO 8608 A-D at 10/20/30 m/s (two seeds), speed humps, potholes, steps and swept sines
scenarios:
  # ---- tuning
  - {name: iso_A_10mps_s1, split: tuning, kind: iso8608, road_class: A, speed_mps: 10.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_A_20mps_s1, split: tuning, kind: iso8608, road_class: A, speed_mps: 20.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_A_30mps_s1, split: tuning, kind: iso8608, road_class: A, speed_mps: 30.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_B_10mps_s1, split: tuning, kind: iso8608, road_class: B, speed_mps: 10.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_B_20mps_s1, split: tuning, kind: iso8608, road_class: B, speed_mps: 20.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_B_30mps_s1, split: tuning, kind: iso8608, road_class: B, speed_mps: 30.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_C_10mps_s1, split: tuning, kind: iso8608, road_class: C, speed_mps: 10.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_C_20mps_s1, split: tuning, kind: iso8608, road_class: C, speed_mps: 20.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_C_30mps_s1, split: tuning, kind: iso8608, road_class: C, speed_mps: 30.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_D_10mps_s1, split: tuning, kind: iso8608, road_class: D, speed_mps: 10.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_D_20mps_s1, split: tuning, kind: iso8608, road_class: D, speed_mps: 20.0, road_seed: 1, duration_s: 10.0}
  - {name: iso_D_30mps_s1, split: tuning, kind: iso8608, road_class: D, speed_mps: 30.0, road_seed: 1, duration_s: 10.0}
  - name: hump_30kmh
    split: tuning
    kind: speed_hump
    description: circular speed hump 75 mm x 3.7 m at 30 km/h
    speed_mps: 8.333
    lead_in_m: 10.0
    height_m: 0.075
    length_m: 3.7
    shape: circular
    duration_s: 6.0
  - name: pothole_50kmh
    split: tuning
    kind: pothole
    description: pothole 50 mm deep, 0.8 m long, 0.15 m smooth walls, at 50 km/h
    speed_mps: 13.889
    lead_in_m: 14.0
    depth_m: 0.05
    length_m: 0.8
    edge: smooth
    edge_length_m: 0.15
    duration_s: 4.0
  - name: step_up_5cm
    split: tuning
    kind: step
    description: step up 50 mm over a 0.2 m smooth ramp (tyre envelope) at 36 km/h
    speed_mps: 10.0
    lead_in_m: 10.0
    height_m: 0.05
    ramp_length_m: 0.2
    edge: smooth
    duration_s: 5.0
  - name: sweep_disp_5mm
    split: tuning
    kind: swept_sine
    description: log sweep 0.5-20 Hz in 60 s, 5 mm constant displacement, at 20 m/s
    speed_mps: 20.0
    lead_in_m: 40.0
    amplitude_m: 0.005
    f_start_hz: 0.5
    f_end_hz: 20.0
    sweep_duration_s: 60.0
    sweep: log
    amplitude_mode: displacement
    duration_s: 64.0
  # ---- heldout
  - {name: iso_A_10mps_s2, split: test, kind: iso8608, road_class: A, speed_mps: 10.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_A_20mps_s2, split: test, kind: iso8608, road_class: A, speed_mps: 20.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_A_30mps_s2, split: test, kind: iso8608, road_class: A, speed_mps: 30.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_B_10mps_s2, split: test, kind: iso8608, road_class: B, speed_mps: 10.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_B_20mps_s2, split: test, kind: iso8608, road_class: B, speed_mps: 20.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_B_30mps_s2, split: test, kind: iso8608, road_class: B, speed_mps: 30.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_C_10mps_s2, split: test, kind: iso8608, road_class: C, speed_mps: 10.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_C_20mps_s2, split: test, kind: iso8608, road_class: C, speed_mps: 20.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_C_30mps_s2, split: test, kind: iso8608, road_class: C, speed_mps: 30.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_D_10mps_s2, split: test, kind: iso8608, road_class: D, speed_mps: 10.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_D_20mps_s2, split: test, kind: iso8608, road_class: D, speed_mps: 20.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_D_30mps_s2, split: test, kind: iso8608, road_class: D, speed_mps: 30.0, road_seed: 2, duration_s: 10.0}
  - {name: iso_B_15mps_s3, split: test, kind: iso8608, road_class: B, speed_mps: 15.0, road_seed: 3, duration_s: 10.0}
  - {name: iso_C_25mps_s4, split: test, kind: iso8608, road_class: C, speed_mps: 25.0, road_seed: 4, duration_s: 10.0}
  - {name: iso_D_15mps_s5, split: test, kind: iso8608, road_class: D, speed_mps: 15.0, road_seed: 5, duration_s: 10.0}
  - name: hump_40kmh
    split: test
    kind: speed_hump
    description: circular speed hump 75 mm x 3.7 m at 40 km/h
    speed_mps: 11.111
    lead_in_m: 11.0
    height_m: 0.075
    length_m: 3.7
    shape: circular
    duration_s: 6.0
  - name: pothole_30kmh
    split: test
    kind: pothole
    description: pothole 50 mm deep, 0.8 m long, 0.15 m smooth walls, at 30 km/h
    speed_mps: 8.333
    lead_in_m: 8.0
    depth_m: 0.05
    length_m: 0.8
    edge: smooth
    edge_length_m: 0.15
    duration_s: 4.0
  - name: pothole_70kmh
    split: test
    kind: pothole
    description: pothole 50 mm deep, 0.8 m long, 0.15 m smooth walls, at 70 km/h
    speed_mps: 19.444
    lead_in_m: 20.0
    depth_m: 0.05
    length_m: 0.8
    edge: smooth
    edge_length_m: 0.15
    duration_s: 4.0
  - name: step_down_5cm
    split: test
    kind: step
    description: step down 50 mm over a 0.2 m smooth ramp at 36 km/h
    speed_mps: 10.0
    lead_in_m: 10.0
    height_m: -0.05
    ramp_length_m: 0.2
    edge: smooth
    duration_s: 5.0
  - name: step_up_3cm_54kmh
    split: test
    kind: step
    description: step up 30 mm over a 0.2 m smooth ramp at 54 km/h
    speed_mps: 15.0
    lead_in_m: 15.0
    height_m: 0.03
    ramp_length_m: 0.2
    edge: smooth
    duration_s: 5.0
  - name: sweep_vel_63mmps
    split: test
    kind: swept_sine
    description: log sweep 0.5-20 Hz in 60 s, constant road velocity 63 mm/s (20 mm at 0.5 Hz), at 20 m/s
    speed_mps: 20.0
    lead_in_m: 40.0
    amplitude_m: 0.02
    f_start_hz: 0.5
    f_end_hz: 20.0
    sweep_duration_s: 60.0
    sweep: log
    amplitude_mode: velocity
    duration_s: 64.0

name: imazu_16
description: 'Imazu (1987) encounter 16: own ship north at 2.0 m/s, targets on collision courses [45, 90, 270] deg (marine), collision point 300 m ahead at t = 150 s.'
map:
  file: open_water.txt
  resolution: 10.0
  origin: [0.0, 0.0]
start: [400.0, 100.0, 90.0]
start_speed: 2.0
goal: [400.0, 700.0]
goal_tolerance: 5.0
time_limit: 600.0
physics_dt: 0.1
control_dt: 0.5
stuck_time: 30.0
stuck_progress: 0.1
planner: astar
vehicle: {robot_radius: 2.0, v_max: 2.0, max_yaw_rate_deg: 15.0, a_v_max: 0.5, max_yaw_accel_deg: 15.0}
dwa: {dt: 0.5, predict_time: 10.0, sensing_range: 100.0, safety_margin: 5.0, caution_margin: 10.0, clearance_cap: 30.0, lookahead: 40.0}
obstacles:
- name: TS1
  radius: 5.0
  velocity: [1.414214, 1.414214]
  start: [187.867966, 187.867966]
- name: TS2
  radius: 5.0
  velocity: [2.0, 0.0]
  start: [100.0, 400.0]
- name: TS3
  radius: 5.0
  velocity: [-2.0, 0.0]
  start: [700.0, 400.0]

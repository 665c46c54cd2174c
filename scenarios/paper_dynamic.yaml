# The paper's dynamic obstacle avoidance case (section 4.3, Figs. 14-15), SPEC section 8.
# 40x40 map of section 4.2, 0-based cells, resolution 1 m: metres = cells.
# Why each number is what it is: docs/simulation.md, "The paper case".
name: paper_dynamic
description: >-
  Paper 4.3: hybrid global path (improved A* + node optimisation + Bezier) from cell
  (0,0) to (39,39), DWA avoiding one moving obstacle that crosses the route.
map: maps/paper_40x40.txt
start: [0.5, 0.5, 45.0]        # centre of cell (0,0) [m], heading [deg, CCW from east]
goal: [39.5, 39.5]             # centre of cell (39,39) [m]
goal_tolerance: 0.3            # [m]
time_limit: 3000.0             # [s] (the route takes about 1900 s at 0.03 m/s)
physics_dt: 0.1                # [s]
control_dt: 0.5                # [s] DWA decisions; at 0.03 m/s the USV moves 1.5 cm per period
inflation_margin: 0.4          # [m] global plan on the map inflated by 0.1 + 0.4 (paper safe radius)
seed: 0
planner:
  type: hybrid
vehicle:
  robot_radius: 0.1            # [m] paper section 4
  v_min: 0.0
  v_max: 0.03                  # [m/s] paper: 0.03 cells/s (cruise, starting from rest)
  max_yaw_rate_deg: 20.0       # [deg/s] paper
  a_v_max: 0.005               # [m/s^2] not in the paper: reaches cruise in 6 s
  max_yaw_accel_deg: 50.0      # [deg/s^2] paper
dwa:
  dt: 0.5                      # [s] rollout step; time scaled x5 vs the paper's T = 0.1
  predict_time: 15.0           # [s] horizon: 0.45 m at cruise (4.5 hull radii)
  v_samples: 20
  omega_samples: 18
  alpha: 1.0                   # heading
  beta: 0.3                    # clearance
  gamma: 0.4                   # velocity
  delta: 0.3                   # time to collision
  progress_weight: 0.5         # ours: approach to the look-ahead point
  smoothness_weight: 1.0       # ours: damps yaw-rate chatter (0.2 gave 0 <-> -20 deg/s flips)
  clearance_cap: 1.0           # [m]
  sensing_range: 3.0           # [m] moving obstacles trigger inside this gap
  safety_margin: 0.4           # [m] paper safe radius, kept from the moving obstacle
  static_margin: 0.1           # [m] kept from the map
  caution_margin: 0.5          # [m]
  lookahead: 1.5               # [m]
  stuck_time: 120.0            # [s]
  stuck_progress: 0.1          # [m]
obstacles:
  # Paper: from (19,24) to (30,16), 1-based -> cells (18,23) -> (29,15), centres +0.5,
  # at 0.01 cells/s. Radius and start time are ours (the paper gives neither): the
  # start time makes the obstacle reach the route's crossing point when the USV does.
  - name: paper moving obstacle
    radius: 0.5
    waypoints: [[18.5, 23.5], [29.5, 15.5]]
    speed: 0.01
    start_time: 23.0

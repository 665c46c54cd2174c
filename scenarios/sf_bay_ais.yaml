# Real coastline + real vessel traffic: a fast USV crossing San Francisco Bay among the
# vessels reported by AIS on 2022-01-03 00:00-00:25 UTC. Not a scenario for `usvplan simulate`
# itself: usvplan.traffic.scenario.traffic_scenario() turns it into one (the coastline from
# the GLOBE land mask, the obstacles from the AIS file), see examples/sf_bay_traffic.py.
name: sf_bay_ais
coast:
  bounds_deg: [37.70, -122.52, 37.90, -122.30]   # south, west, north, east
  resolution: 200.0                              # [m]
ais:                                             # the file is given when the template is used
  min_speed_kn: 1.0                              # leave out moored vessels
  margin: 0.0                                    # [m] added to half the hull length
start_latlon: [37.8415, -122.4598, -30.0]        # off Sausalito [deg], heading [deg CCW from east]
goal_latlon: [37.7910, -122.3599]                # off the Oakland outer harbour [deg]
goal_tolerance: 100.0                            # [m]
time_limit: 1500.0                               # [s] the AIS data covers 25 min
physics_dt: 0.5                                  # [s]
control_dt: 1.0                                  # [s]
inflation_margin: 30.0                           # [m]
planner: {type: hybrid, safe_radius: 80.0, robot_radius: 3.0, margin: 30.0, endpoints: relaxed}
vehicle:
  robot_radius: 3.0          # [m] a 6 m USV
  v_min: 0.0
  v_max: 8.0                 # [m/s] about 15.5 kn
  max_yaw_rate_deg: 10.0
  a_v_max: 0.5
  max_yaw_accel_deg: 10.0
dwa:
  dt: 1.0
  predict_time: 40.0         # [s] 320 m at full speed
  clearance_cap: 300.0       # [m]
  sensing_range: 1500.0      # [m] vessels inside this gap trigger avoidance
  safety_margin: 50.0        # [m] kept between the USV and a vessel's disc
  static_margin: 20.0        # [m] kept from the coast
  caution_margin: 150.0      # [m]
  lookahead: 400.0           # [m]
  stuck_time: 120.0          # [s]
  stuck_progress: 20.0       # [m]

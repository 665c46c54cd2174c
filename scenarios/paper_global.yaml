# The global-planning experiments of the paper, run by `usvplan reproduce global`
# (read by usvplan.experiments.paper_global; format documented there and in docs/pipeline.md).
#
# Cells are 0-based (x, y), y up: the paper's 1-based coordinates minus 1.
# `maps` are text grids relative to this file (`#` blocked, `.` free, first line = top row).
# Each row names a planner spec for the PLANNERS registry and the paper's reported figures
# (SPEC section 10; time in seconds, MATLAB 2024a on an i5-10300H; null = not reported).

maps:
  paper_10x10: maps/paper_10x10.txt
  paper_20x20: maps/paper_20x20.txt
  paper_40x40: maps/paper_40x40.txt

tables:
  table1:
    title: "Table 1: A* (corner rule cut) with different heuristics, 20x20, (2,2) -> (19,19)"
    map: paper_20x20
    start: [1, 1]
    goal: [18, 18]
    rows:
      - label: Manhattan
        planner: {type: astar, corner: cut, heuristic: manhattan}
        paper: {turning_points: 9, length: 26.97, time_s: 0.018, smooth: null}
      - label: Euclidean
        planner: {type: astar, corner: cut, heuristic: euclidean}
        paper: {turning_points: 11, length: 26.97, time_s: 0.032, smooth: null}
      - label: Chebyshev
        planner: {type: astar, corner: cut, heuristic: chebyshev}
        paper: {turning_points: 12, length: 26.97, time_s: 0.12, smooth: null}
      - label: Octile (not in the paper)
        planner: {type: astar, corner: cut, heuristic: octile}
        paper: {turning_points: null, length: null, time_s: null, smooth: null}

  table3:
    title: "Table 3: A* and improvements 1-3, 20x20, (2,2) -> (19,19)"
    map: paper_20x20
    start: [1, 1]
    goal: [18, 18]
    rows:
      - label: A-Star
        planner: {type: astar, corner: cut}
        paper: {turning_points: 9, length: 26.97, time_s: 0.325, smooth: false}
      - label: Improvement 1
        planner: {type: improved_astar}
        paper: {turning_points: 11, length: 29.31, time_s: 0.078, smooth: false}
      - label: Improvement 2
        planner: {type: improved_astar+prune}
        paper: {turning_points: 5, length: 27.64, time_s: 0.068, smooth: false}
      - label: Improvement 3
        planner: {type: improved_astar+prune+bezier_paper}
        paper: {turning_points: 5, length: 27.17, time_s: 0.071, smooth: true}
      - label: Ours (G2, not in the paper)
        planner: {type: hybrid}
        paper: {turning_points: null, length: null, time_s: null, smooth: null}

  table4:
    title: "Table 4: comparison with other algorithms, 40x40, (1,1) -> (40,40)"
    map: paper_40x40
    start: [0, 0]
    goal: [39, 39]
    rows:
      - label: A-Star
        planner: {type: astar, corner: cut}
        paper: {turning_points: 9, length: 58.08, time_s: 0.312, smooth: false}
      - label: JPS
        planner: {type: jps}
        paper: {turning_points: 9, length: 73.21, time_s: 0.075, smooth: false}
      - label: RRT
        planner: {type: rrt, seed: 0}
        paper: {turning_points: 58, length: 68.00, time_s: 0.044, smooth: false}
      - label: Weighted A*
        planner: {type: weighted_astar, corner: cut}
        paper: {turning_points: 9, length: 58.08, time_s: 0.032, smooth: false}
      - label: Theta*
        planner: {type: theta_star}
        paper: {turning_points: 11, length: 61.01, time_s: 0.082, smooth: false}
      - label: Ours (paper smoothing)
        planner: {type: improved_astar+prune+bezier_paper}
        paper: {turning_points: 5, length: 56.13, time_s: 0.143, smooth: true}
      - label: Ours (G2)
        planner: {type: hybrid}
        paper: {turning_points: 5, length: 56.13, time_s: 0.143, smooth: true}

# Figures: each panel is one planner's path on the map (nodes drawn as circles).
figures:
  fig2:
    title: "Fig. 2: A* with the Manhattan, Euclidean and Chebyshev heuristics"
    map: paper_20x20
    start: [1, 1]
    goal: [18, 18]
    panels:
      - {label: "(a) Manhattan", planner: {type: astar, corner: cut, heuristic: manhattan}}
      - {label: "(b) Euclidean", planner: {type: astar, corner: cut, heuristic: euclidean}}
      - {label: "(c) Chebyshev", planner: {type: astar, corner: cut, heuristic: chebyshev}}
  fig5:
    title: "Fig. 5: traditional A* vs the improved search strategy, 10x10, (1,1) -> (8,9)"
    map: paper_10x10
    start: [0, 0]
    goal: [7, 8]
    panels:
      - {label: "(a) traditional A*", planner: {type: astar, corner: cut}}
      - {label: "(b) improved A*", planner: {type: improved_astar}}
  fig8:
    title: "Fig. 8: node optimisation, 20x20, (1,1) -> (20,17)"
    map: paper_20x20
    start: [0, 0]
    goal: [19, 16]
    panels:
      - {label: "(a) traditional A*", planner: {type: astar, corner: cut}}
      - {label: "(b) node optimisation", planner: {type: improved_astar+prune}}
  fig12:
    title: "Fig. 12: A* and improvements 1-3, 20x20, (2,2) -> (19,19)"
    map: paper_20x20
    start: [1, 1]
    goal: [18, 18]
    panels:
      - {label: "(a) A*", planner: {type: astar, corner: cut}}
      - {label: "(b) improvement 1", planner: {type: improved_astar}}
      - {label: "(c) improvement 2", planner: {type: improved_astar+prune}}
      - {label: "(d) improvement 3", planner: {type: improved_astar+prune+bezier_paper}}
      - {label: "(e) ours, G2", planner: {type: hybrid}}
  fig13:
    title: "Fig. 13: comparison of algorithms, 40x40, (1,1) -> (40,40)"
    map: paper_40x40
    start: [0, 0]
    goal: [39, 39]
    panels:
      - {label: "A*", planner: {type: astar, corner: cut}}
      - {label: "JPS", planner: {type: jps}}
      - {label: "RRT", planner: {type: rrt, seed: 0}}
      - {label: "Weighted A*", planner: {type: weighted_astar, corner: cut}}
      - {label: "Theta*", planner: {type: theta_star}}
      - {label: "ours (paper smoothing)", planner: {type: improved_astar+prune+bezier_paper}}
      - {label: "ours (G2)", planner: {type: hybrid}}

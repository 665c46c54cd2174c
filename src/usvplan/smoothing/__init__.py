"""Path post-processing: node optimisation (prune) and Bezier smoothing."""

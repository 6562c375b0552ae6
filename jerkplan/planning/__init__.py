"""Planning: judging candidate trajectories against a problem, and the solve pipeline."""

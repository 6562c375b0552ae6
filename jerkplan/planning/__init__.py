"""Planning: the GA's fitness of a problem, the report of one trajectory, the solve pipeline."""

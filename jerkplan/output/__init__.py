"""Side effects at the edge: the trajectory CSV, the JSON summary, PNG figures, atomic writes."""

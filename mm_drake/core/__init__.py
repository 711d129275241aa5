"""Small helpers every layer uses: checks, named layouts, the trajectory, metrics."""

"""The cooperative systems: the Team seam, the paper's pair, planar and spatial teams."""

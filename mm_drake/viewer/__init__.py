"""Drake's Meshcat: scenes, recordings, the live view."""

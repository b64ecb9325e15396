"""pickcell cell layer."""

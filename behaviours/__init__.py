"""pickcell behaviours layer."""

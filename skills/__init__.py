"""pickcell skills layer."""

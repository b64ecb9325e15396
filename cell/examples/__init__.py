"""Example trees written with pickcell's building blocks (see ``one_class.py``)."""

"""Robot interface and backends of the pick cell (``robots.pybullet`` is the simulated cell)."""

"""Perception: suction affordance maps from RGB-D frames and the paper's metric Φ that judges them.

Modules:
    geometry: float32 point clouds and heights above the table from an :class:`RGBDFrame`.
    analytic: the analytic suction affordance (flat, upward-facing patches the cup fits on).
    convnet: the Affordance ConvNet (architecture, pre-processing, weight files).
    phi: the metric Φ = λ_f·Φ_f + λ_d·Φ_d + λ_v·v_M of an affordance map.
    overlay: pictures of a map and its Φ for reports.
    synthetic: ray-cast RGB-D frames of boxes on the table, for tests and benchmarks.
"""

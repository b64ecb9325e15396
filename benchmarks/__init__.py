"""Speed and quality measurements of pickcell, one module per subject.

Run one from the repository root as a script, ``python benchmarks/NAME.py [options]``, or as a
module, ``python -m benchmarks.NAME [options]`` (``make bench`` runs them all); each prints one
JSON object on its last line.  The package is importable (``from benchmarks.perception import
roc_auc``): tests drive a benchmark's functions on small inputs, and one benchmark may use
another's measurement.  Benchmarks may import any of ``robots``, ``skills``, ``behaviours`` and
``cell``; nothing there imports them.
"""

"""``pickcell eval``: the paper's two experiments, push policies side by side on the same scenes.

Episode k of every policy runs scenario file k mod n (files in the order given, folders sorted)
with seed ``--seed + k``, so the policies meet the same scenes; with ``--jitter`` each explicit
scene is also moved by a small rigid jitter drawn from that seed (the same for every policy).  Each
episode is one run of the real behaviour tree through :class:`~cell.cell.Cell`.

- ``paper-sim`` (paper, "Experiment of DQN Performance in Simulation Environment"): the object at
  p_M is removed when Φ passes 0.85; a test succeeds when 5 are removed within 30 operations.
  Metrics: operations per test, Φ increment per push (mean over pushes of the Φ after minus the Φ
  before; a push that spends the last operation has no Φ after and is left out), test success rate.
- ``paper-real`` (paper, "Robotic Experiments"): every lift is real (the simulated seal); a test
  fails after 3 failed lifts in a row at the same object and succeeds when all objects are lifted
  (into their bins).  Metrics: objects grasped per test (distinct objects that ended in a bin),
  suction success rate (lifts succeeded / lift attempts, over all tests), test success rate.
  Policy ``none`` (reported as ``static``) is the static affordance map; ``dqn`` and ``random``
  are active exploration.

Beside the paper's, the metrics push-grasp benchmarks report (both protocols, pooled over the
tests): ``completion_rate`` (tests whose every object ended in a bin, or was removed),
``grasp_success_rate`` (lifts succeeded / lift attempts, both grasp modes) and
``grasp_success_rate_by_mode`` (every grasp mode of ``skills.grasp_modes`` apart;
``suction_success_rate`` is the suction mode's), and ``action_efficiency`` (objects picked /
operations).  The counts per grasp mode are the run record's (the report's
``lift_attempts_by_mode`` and ``lifts_succeeded_by_mode``).

``--out DIR`` receives ``summary.json`` (docs/experiments.md lists its keys: ``protocol`` and one row per policy),
``episodes.json`` (one row per episode) and ``phi.png`` (mean Φ at each evaluated map, the paper's
"Metric Over Operations").  ``--workers N`` runs episodes in N processes; the results do not
depend on N.
"""

from __future__ import annotations

from cell.evaluation.episodes import (
    POLICY_ALIASES,
    REPORTED_NAME,
    Episode,
    evaluate,
    phi_increments,
    plan_episodes,
    run_episode,
)
from cell.evaluation.metrics import grasp_metrics, mean_phi_by_operation, summarise
from cell.evaluation.table import METHOD_LABEL, format_table

__all__ = ["METHOD_LABEL", "POLICY_ALIASES", "REPORTED_NAME", "Episode", "evaluate", "format_table", "grasp_metrics",
           "mean_phi_by_operation", "phi_increments", "plan_episodes", "run_episode", "summarise"]

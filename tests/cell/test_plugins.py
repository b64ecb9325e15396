"""Backends and grasp modes are plug-ins: an installed package's entry point is all it takes to add one,
and the rest of the cell asks the registration (its settings in the scenario reader and the key table,
its judge, its executor; a mode's behaviours, events and counts)."""

from __future__ import annotations

from dataclasses import dataclass
from importlib.metadata import EntryPoint

import pytest

import cell.backends
import skills.grasp_modes
from cell.backends import Backend, BackendParts, BuildRequest
from cell.backends.sim import SIM
from cell.errors import ScenarioError
from cell.scenario import parse_scenario
from cell.scenario.keys import key_table
from cell.settings import Number, setting
from skills.grasp_modes.fingers import FingerMode
from skills.limits import MotionLimits

RED = {"name": "r", "shape": "box", "class": "red", "size": [0.05, 0.05, 0.05], "position": [0.5, 0.0]}


@dataclass(frozen=True)
class BenchSettings:
    """A bench of our own: the simulated cell, its motions slowed."""

    slowdown: float = setting(Number(1.0, 10.0), "how much slower than the production limits the arm moves", 2.0)


def _build_bench(request: BuildRequest) -> BackendParts:
    from dataclasses import replace

    parts = SIM.build(BuildRequest(request.scenario, SIM.settings(), request.seed))
    limits, slowdown = parts.limits, request.settings.slowdown
    parts.limits = replace(limits, velocity_scale=limits.velocity_scale / slowdown,
                           cartesian_speed=limits.cartesian_speed / slowdown,
                           angular_speed=limits.angular_speed / slowdown)
    parts.judge = None  # a bench judged by nobody, as the registration says
    return parts


BENCH = Backend("bench", "the simulated cell, slowed down (a test's own backend)", BenchSettings, _build_bench,
                judged=False, realtime=False)


class TwoFingerTips(FingerMode):
    """The fingers again, under another name (a test's own grasp mode)."""

    name = "tips"
    title = "Tips"
    target_key = "tips_grasp"


@pytest.fixture
def bench_backend(monkeypatch):
    monkeypatch.setattr(cell.backends.metadata, "entry_points",
                        lambda group=None: [EntryPoint("bench", f"{__name__}:BENCH", cell.backends.ENTRY_POINT_GROUP)]
                        if group == cell.backends.ENTRY_POINT_GROUP else [])
    cell.backends.registered.cache_clear()
    yield
    cell.backends.registered.cache_clear()


@pytest.fixture
def tips_mode(monkeypatch):
    monkeypatch.setattr(skills.grasp_modes.metadata, "entry_points",
                        lambda group=None: [EntryPoint("tips", f"{__name__}:TwoFingerTips", group)]
                        if group == skills.grasp_modes.ENTRY_POINT_GROUP else [])
    skills.grasp_modes.grasp_mode_classes.cache_clear()
    yield
    skills.grasp_modes.grasp_mode_classes.cache_clear()


def scene(**backend):
    return parse_scenario({"name": "plug-in", "tree": "static_pick_and_sort", "objects": [RED], "sort": {"red": "left"},
                           "backend": backend}, "<plug-in>")


def test_a_backend_of_an_installed_package_is_read_checked_and_listed(bench_backend):
    assert cell.backends.backend_names() == ("sim", "ur-emulated", "ur", "bench")
    scenario = scene(kind="bench", settings={"slowdown": 4})
    assert scenario.backend.settings == BenchSettings(slowdown=4.0)
    with pytest.raises(ScenarioError) as caught:
        scene(kind="bench", settings={"slowdown": 40, "speed": 1})
    assert caught.value.problems == ["backend.settings.speed: unknown key (expected one of: slowdown)",
                                     "backend.settings.slowdown: expected a number in [1, 10], got 40"]
    assert "| `backend.settings.slowdown` |" in key_table() and "(with `kind: bench`)" in key_table()
    assert scene().with_overrides(backend="bench").backend.settings == BenchSettings()


@pytest.mark.slow
def test_a_cell_asks_the_registration_not_the_name(bench_backend):
    from cell.cell import Cell

    with Cell(scene(kind="bench", settings={"slowdown": 2})) as run:
        report = run.run()
        assert run.limits.velocity_scale == pytest.approx(MotionLimits.fast().velocity_scale / 2)
    assert report["backend"] == "bench" and report["success"]
    assert report["objects_sorted_correctly"] == "unknown", "no judge: nobody says where the object ended"
    with pytest.raises(Exception, match="the bench backend has none"):
        Cell.from_scenario(scene(kind="bench").with_overrides(protocol="paper-sim"))


def test_a_grasp_mode_of_an_installed_package_gets_behaviours_and_counts(tips_mode):
    from behaviours.lifting import AbortLift, ChooseGrasp, pick_stages
    from behaviours.services import RunRecord
    from cell.evaluation import format_table, grasp_metrics

    assert skills.grasp_modes.grasp_mode_names() == ("suction", "fingers", "tips")
    choose = ChooseGrasp("tips")
    assert choose.name == "ChooseTipsGrasp" and "tips_grasp" in choose.writes
    assert [stage.name for stage in pick_stages("tips")] == ["ExecuteFingerGrasp"]
    assert AbortLift("tips").name == "AbortTipsLift"
    record = RunRecord()
    for event in ({"event": "lift_attempt", "mode": "tips"}, {"event": "lift_succeeded", "mode": "tips"}):
        record.observe(event)
    assert record.lift_attempts_by_mode == {"tips": 1} and record.lifts_succeeded_by_mode == {"tips": 1}
    row = {"policy": "static", "episodes": 1, "operations": 1, "lift_attempts_by_mode": {"tips": 1},
           "lifts_succeeded_by_mode": {"tips": 1}, "objects_total": 1, "objects_picked": 1, "objects_removed": 0}
    metrics = grasp_metrics([row])
    assert metrics["grasp_success_rate_by_mode"] == {"suction": None, "fingers": None, "tips": 1.0}
    assert "suction / fingers / tips" in format_table("paper-real", [{
        **row, **metrics, "success_rate": 1.0, "objects_per_test": 1.0, "phi_increment_per_push": None}])


def test_a_registration_whose_name_does_not_match_is_refused(monkeypatch):
    monkeypatch.setattr(skills.grasp_modes.metadata, "entry_points",
                        lambda group=None: [EntryPoint("pinch", f"{__name__}:TwoFingerTips", group)]
                        if group == skills.grasp_modes.ENTRY_POINT_GROUP else [])
    skills.grasp_modes.grasp_mode_classes.cache_clear()
    try:
        with pytest.raises(TypeError, match="grasp mode 'pinch' is registered as TwoFingerTips, whose name is 'tips'"):
            skills.grasp_modes.grasp_mode_names()
    finally:
        skills.grasp_modes.grasp_mode_classes.cache_clear()

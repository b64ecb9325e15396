"""benchmarks/seeds.py: the README's experiments once per weight file, mean ± sd over the files."""

from __future__ import annotations

from pathlib import Path

import pytest

from benchmarks import seeds

ROOT = Path(__file__).resolve().parents[2]
WEIGHTS = ROOT / "skills" / "policy" / "weights" / "push_dqn.pt"


def test_one_weight_file_twice_gives_the_same_result_and_no_spread(run_benchmark, monkeypatch):
    folder, protocol, _, jitter, metrics = seeds.EXPERIMENTS["challenging"]
    monkeypatch.setitem(seeds.EXPERIMENTS, "challenging", (folder, protocol, 2, jitter, metrics))
    result = run_benchmark(seeds, [WEIGHTS, WEIGHTS, "--workers", "1", "--experiments", "challenging"])
    assert list(result) == ["challenging"]
    for metric in metrics:
        first, second = result["challenging"][metric]["values"]
        assert first == second, "the same weights on the same episodes decide the same"
        assert result["challenging"][metric]["sd"] == 0.0


def test_a_weight_file_without_its_sidecar_is_refused_by_name(tmp_path, capsys):
    lone = tmp_path / "lone.pt"
    lone.write_bytes(WEIGHTS.read_bytes())
    with pytest.raises(SystemExit):
        seeds.main([str(lone)])
    assert str(lone) in capsys.readouterr().err

"""PyBullet's build banner is silenced (``robots.pybullet.bullet``) and nothing else is."""

from __future__ import annotations

from robots.pybullet.bullet import import_quietly


def test_importing_the_simulated_cell_prints_nothing(child_process):
    done = child_process.python("-c", "import robots.pybullet", timeout=60, check=True)
    assert done.stdout == "" and done.stderr == ""


def test_the_emulators_world_module_prints_nothing_either(child_process):
    done = child_process.python("-c", "import robots.ur.emulator.sim_world", timeout=60, check=True)
    assert done.stdout == "" and done.stderr == ""


def test_output_before_and_after_the_import_is_kept(child_process):
    done = child_process.python("-c", "import sys; print('before'); print('before', file=sys.stderr); "
                                "import robots.pybullet; import pybullet; print('after'); "
                                "print('after', file=sys.stderr)", timeout=60, check=True)
    assert done.stdout == "before\nafter\n" and done.stderr == "before\nafter\n"


def _noisy_module(tmp_path, monkeypatch, name: str) -> None:
    """A module that writes to descriptors 1 and 2 when imported, as a C extension's printf does."""
    (tmp_path / f"{name}.py").write_text("import os\nos.write(1, b'banner 1\\n')\nos.write(2, b'banner 2\\n')\n")
    monkeypatch.syspath_prepend(str(tmp_path))


def test_the_descriptors_are_silenced_under_pytests_descriptor_capture(tmp_path, monkeypatch, capfd):
    _noisy_module(tmp_path, monkeypatch, "noisy_fd")
    print("kept")
    assert import_quietly("noisy_fd").__name__ == "noisy_fd"
    print("kept too")
    out, err = capfd.readouterr()
    assert out == "kept\nkept too\n" and err == ""


def test_it_works_when_sys_stdout_is_not_a_real_descriptor(tmp_path, monkeypatch, capsys):
    _noisy_module(tmp_path, monkeypatch, "noisy_sys")  # capsys: sys.stdout is a buffer without fileno()
    assert import_quietly("noisy_sys").__name__ == "noisy_sys"
    assert capsys.readouterr().out == ""

"""``pickcell emulate-ur``: refuses non-loopback hosts with exit 2, serves until stopped."""

from __future__ import annotations

import threading

from cell.cli import main


def test_non_loopback_host_is_a_user_error(capsys):
    assert main(["emulate-ur", "--host", "192.168.1.10"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "127.0.0" in err[0] and "192.168.1.10" in err[0]


def test_emulate_ur_serves_the_dashboard_until_stopped(emulate_ur_until_asked):
    emulate_ur_until_asked(["--host", "127.0.0.1", "--rtde-port", "0", "--dashboard-port", "0", "--script-port", "0",
                            "--secondary-port", "0", "--gripper-port", "0"])
    assert not [th for th in threading.enumerate() if th.name.startswith("ur-emu")]

"""``pickcell emulate-ur``: refuses non-loopback hosts with exit 2, serves until stopped."""

from __future__ import annotations

import signal
import subprocess
import threading

from cell.cli import EXIT_INTERRUPTED, main
from robots.ur.emulator.remote import free_loopback_host


def test_non_loopback_host_is_a_user_error(capsys):
    assert main(["emulate-ur", "--host", "192.168.1.10"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "127.0.0" in err[0] and "192.168.1.10" in err[0]


def test_emulate_ur_serves_the_dashboard_until_stopped(emulate_ur_until_asked):
    emulate_ur_until_asked(["--host", "127.0.0.1", "--rtde-port", "0", "--dashboard-port", "0", "--script-port", "0",
                            "--secondary-port", "0", "--gripper-port", "0"])
    assert not [th for th in threading.enumerate() if th.name.startswith("ur-emu")]


def test_ctrl_c_on_emulate_ur_says_it_stopped_and_exits_130(child_process):
    """Ctrl-C (SIGINT) on ``pickcell emulate-ur`` in its own process: the line saying it stopped, status 130."""
    host = free_loopback_host()
    proc = child_process.popen("-m", "cell.cli", "emulate-ur", "--host", host,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    started = proc.stdout.readline()  # blocks until the emulator says where it listens
    assert started.startswith(f"emulated UR controller on {host}") and "dashboard" in started, started
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == EXIT_INTERRUPTED == 130, err
    assert f"pickcell emulate-ur: stopped (Ctrl-C); the emulated controller on {host} is closed" in err, err
    assert "Traceback" not in err, err

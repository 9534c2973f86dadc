"""Ctrl-C: one line on stderr, exit status 130, no process left behind.

Each command runs as the executable a user runs, in a session of its own, and gets
SIGINT as a terminal sends it: to every process of its group (the study's worker
processes included).
"""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from transmissibility.cli import INTERRUPTED
from transmissibility.study.store import read_status

EXE = str(Path(sys.executable).parent / "transmissibility")
# generous: the machine may be busy; a run that hangs fails the test rather than CI
DEADLINE = 240


def _start(args, cwd):
    return subprocess.Popen(
        [EXE, *args],
        cwd=cwd,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _ctrl_c(proc) -> tuple[str, str]:
    """SIGINT to the whole process group, as a terminal sends it; stdout and stderr."""
    os.killpg(proc.pid, signal.SIGINT)
    try:
        return proc.communicate(timeout=DEADLINE)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        pytest.fail("the command did not stop on Ctrl-C")


def _group_gone(pgid: int, timeout: float = 30.0) -> bool:
    """Whether every process of the group has exited (the cluster was shut down)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.2)
    os.killpg(pgid, signal.SIGKILL)
    return False


def test_ctrl_c_during_generate_is_one_line(tmp_path):
    proc = _start(["generate", "--n", "4096", "--out", "p.nc"], tmp_path)
    time.sleep(5)  # well into the jamming (which takes a minute at this N)
    assert proc.poll() is None, "generate finished before it was interrupted"
    _, err = _ctrl_c(proc)
    assert (proc.returncode, err) == (INTERRUPTED, "transmissibility generate: interrupted\n")
    assert not (tmp_path / "p.nc").exists()


def test_ctrl_c_during_a_study_is_one_line_and_says_how_far_it_got(tmp_path):
    store = tmp_path / "s.zarr"
    proc = _start(["study", "run", "small", "--out", "s.zarr", "--workers", "2"], tmp_path)
    deadline = time.monotonic() + DEADLINE
    while proc.poll() is None and time.monotonic() < deadline:
        if (store / "status" / "zarr.json").exists() and np.any(read_status(store) == 1):
            break
        time.sleep(0.1)
    assert proc.poll() is None, "the study finished (or failed) before it was interrupted"
    _, err = _ctrl_c(proc)
    # no traceback of the client, and none of the workers, which never see the signal
    assert proc.returncode == INTERRUPTED and err.count("\n") == 1, err
    done = int(np.sum(read_status(store) == 1))
    assert err == (
        f"transmissibility study run: interrupted: {done} of 6 realisations done ({done} by "
        "this run); run the same command again to resume\n"
    )
    assert 1 <= done < 6
    assert _group_gone(proc.pid), "a worker process outlived the interrupted study"
    # the store's status and figures, then what is left, with every warning an error
    # (in the worker processes too: they inherit the interpreter's -W options)
    strict = [sys.executable, "-W", "error", "-m", "transmissibility", "study"]

    def run(*args):
        return subprocess.run([*strict, *args], cwd=tmp_path, capture_output=True, text=True)

    for args in (["status", "s.zarr"], ["plot", "s.zarr", "--out-dir", "figs"]):
        shown = run(*args)
        assert (shown.returncode, shown.stderr) == (0, ""), shown.stderr
        assert f"partial: {done} of 6 realisations done, {6 - done} pending" in shown.stdout
    resumed = run("run", "small", "--out", "s.zarr", "--workers", "2")
    assert (resumed.returncode, resumed.stderr) == (0, ""), resumed.stderr
    assert f"{6 - done} done, 0 failed, {done} already there, of 6" in resumed.stdout
    shown = run("status", "s.zarr")
    assert "total: 6 done, 0 failed, 0 pending of 6" in shown.stdout
    assert "partial" not in shown.stdout


def test_ctrl_c_during_an_in_process_study_writes_no_half_record(tmp_path):
    """``--workers 0``: the task the interrupt stops is not recorded (neither done nor
    failed: numba can turn the KeyboardInterrupt into another error, which a task
    would record as a failure), and the line counts what the store holds."""
    store = tmp_path / "s.zarr"
    proc = _start(["study", "run", "small", "--out", "s.zarr", "--workers", "0"], tmp_path)
    deadline = time.monotonic() + DEADLINE
    while proc.poll() is None and time.monotonic() < deadline:
        if (store / "status" / "zarr.json").exists() and np.any(read_status(store) == 1):
            break
        time.sleep(0.1)
    time.sleep(0.5)  # into the next task
    assert proc.poll() is None, "the study finished (or failed) before it was interrupted"
    _, err = _ctrl_c(proc)
    status = read_status(store)
    done = int(np.sum(status == 1))
    assert proc.returncode == INTERRUPTED
    assert err == (
        f"transmissibility study run: interrupted: {done} of 6 realisations done ({done} by "
        "this run); run the same command again to resume\n"
    )
    assert not np.any(status == 2)


_LEAK = """
import multiprocessing as mp, os, sys
from multiprocessing import resource_tracker
from transmissibility.study import engine
if sys.argv[1] == "quiet":
    engine._start_resource_tracker(resource_tracker)
else:
    resource_tracker.ensure_running()
lock = mp.get_context("spawn").Lock()  # a named semaphore, registered with the tracker
os._exit(0)  # as a terminated worker's nanny queue: never closed
"""


@pytest.mark.parametrize("start", ["quiet", "plain"])
def test_the_tracker_of_an_interrupted_study_cleans_up_quietly(start):
    """A cluster closed mid-task (``kill -INT PID``) leaves semaphores of the
    terminated workers' queues to the resource tracker, which unlinks them and, as
    started by Python, warns below the run's one-line interrupt; the study's tracker
    does not (the plain start shows that the check can fail)."""
    err = subprocess.run(
        [sys.executable, "-c", _LEAK, start], capture_output=True, text=True
    ).stderr
    if start == "quiet":
        assert err == "", err
    else:
        assert "leaked semaphore" in err, err

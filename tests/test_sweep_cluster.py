"""``dressing sweep`` on a Dask cluster that fails: every wait has a deadline, every ending is one line (issue 34).

Each test runs a real scheduler: a ``dask scheduler`` process and ``dask
worker`` processes (``--no-nanny``, so that a killed worker stays dead), or a
``distributed.LocalCluster``. The sweep runs as ``python -m dressing.cli``
in a process of its own, so that what it prints is all of stderr, up to the
interpreter's exit.
"""

import http.server
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from urllib.parse import urlsplit

import pandas as pd
import pytest

import dressing
from dressing.cli import SWEEP_FAILED_TRIALS, SWEEP_INTERRUPTED, main
from dressing.experiments.sweep import run_sweep, trial_file

ROOT = Path(dressing.__file__).resolve().parents[1]
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), *sys.path]), MPLBACKEND="Agg")
DASK = str(Path(sys.executable).parent / "dask")

SPEC = """\
scenarios = ["user2-elbow"]
methods = ["proposed", "no_high_priority"]
seeds = [1, 2, 3, 4, 5]

[grid]
time_limit = [3.0]
"""
"""Ten trials of about half a second: killed after two, a handful is left."""

RAISES = """\
scenarios = ["user2-elbow"]
methods = ["proposed"]
seeds = [1, 2]

[grid]
time_limit = [3.0]
sleeve.tilt_stiffness = [1e308, 0.1]
"""
"""Four trials, two of which raise: a finite tilt stiffness of 1e308 N·m/rad divides by zero in the sleeve's spring."""


def dask(*args: str) -> subprocess.Popen:
    return subprocess.Popen([DASK, *args], env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@pytest.fixture
def scheduler(tmp_path):
    """A ``dask scheduler`` process on a free port: (process, address)."""
    file = tmp_path / "scheduler.json"
    process = dask("scheduler", "--port", "0", "--no-dashboard", "--scheduler-file", str(file))
    deadline = time.monotonic() + 60
    while not file.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.2)  # the file is written before it is complete
    yield process, json.loads(file.read_text())["address"]
    process.kill()
    process.wait()


def workers(address: str, n: int = 2) -> list[subprocess.Popen]:
    return [dask("worker", address, "--no-nanny", "--nthreads", "1", "--no-dashboard") for _ in range(n)]


def sweep(spec: Path, out: Path, *options: str) -> subprocess.Popen:
    """``dressing sweep`` in a session of its own (its loky workers too), as a terminal's Ctrl-C reaches them.

    Started with SIGINT at its default, as from a terminal: a test run that was itself started in the
    background of a script inherits SIGINT ignored, and the sweep would never see the Ctrl-C.
    """
    argv = [sys.executable, "-m", "dressing.cli", "sweep", str(spec), "--out", str(out), "--quiet", *options]
    return subprocess.Popen(
        argv,
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )


def summaries(out: Path) -> list[Path]:
    return list((out / "trials").glob("*.json"))


def wait_for_summaries(out: Path, n: int, process: subprocess.Popen):
    deadline = time.monotonic() + 120
    while len(summaries(out)) < n and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    assert len(summaries(out)) >= n, process.communicate()


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "spec.toml"
    path.write_text(SPEC)
    return path


@pytest.fixture(scope="module")
def uninterrupted(spec, tmp_path_factory):
    """The spec's sweep on two loky workers, never interrupted: (folder, table)."""
    out = tmp_path_factory.mktemp("uninterrupted")
    return out, run_sweep(spec, out, jobs=2, progress=False).table


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of two worker processes (the new cluster a sweep resumes on)."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=":0") as cluster:
        yield cluster


def assert_same_table(out: Path, reference: tuple[Path, pd.DataFrame], table: pd.DataFrame):
    pd.testing.assert_frame_equal(table, reference[1])
    assert (out / "table.csv").read_bytes() == (reference[0] / "table.csv").read_bytes()
    pd.testing.assert_frame_equal(pd.read_parquet(out / "table.parquet"), reference[1])


def ending(stderr: str) -> str:
    """The sweep's last line on stderr, after checking that nothing there is a traceback."""
    assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
    return stderr.strip().splitlines()[-1]


@pytest.mark.parametrize("killed", ["every worker", "the scheduler"])
def test_a_cluster_lost_mid_sweep_is_one_line_and_resume_on_a_new_cluster_gives_the_uninterrupted_table(
    killed, scheduler, spec, uninterrupted, cluster, tmp_path
):
    process, address = scheduler
    started = workers(address)
    out = tmp_path / "out"
    run = sweep(spec, out, "--scheduler", address, "--wait", "3")
    try:
        wait_for_summaries(out, 2, run)
        lost = time.monotonic()
        for victim in started if killed == "every worker" else [process]:
            victim.kill()
        _, err = run.communicate(timeout=60)
        took = time.monotonic() - lost
    finally:
        for worker in started:
            worker.kill()
    kept = len(summaries(out))
    assert run.returncode == SWEEP_INTERRUPTED and 2 <= kept < 10, err
    reason = "every Dask worker at" if killed == "every worker" else "lost the connection to the Dask scheduler"
    assert ending(err).startswith(f"dressing sweep: {reason}")
    assert ending(err).endswith(f": {kept} of 10 trials kept in {out / 'trials'}; rerun with --resume")
    assert took < (3 + 10 if killed == "every worker" else 10), took  # the --wait deadline (and a poll's reply)
    others = err.strip().splitlines()[:-1]
    assert all(line.startswith("dressing sweep: no Dask worker is alive at") for line in others), err
    assert not (out / "table.parquet").exists()
    before = {p: p.stat().st_mtime_ns for p in summaries(out)}
    resumed = run_sweep(spec, out, scheduler=cluster.scheduler_address, progress=False, resume=True)
    assert (resumed.resumed, resumed.computed) == (kept, 10 - kept)
    assert all(p.stat().st_mtime_ns == t for p, t in before.items())
    assert_same_table(out, uninterrupted, resumed.table)


class Silent(threading.Thread):
    """A port that accepts connections and never says a word."""

    def __init__(self):
        super().__init__(daemon=True)
        self.server = socket.create_server(("127.0.0.1", 0))
        self.address = f"tcp://127.0.0.1:{self.server.getsockname()[1]}"
        self.held = []

    def run(self):
        while True:
            self.held.append(self.server.accept())


class Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def test_a_listening_port_that_is_not_dask_fails_within_30_s_with_one_line_and_nothing_written(spec, tmp_path):
    silent = Silent()
    silent.start()
    out = tmp_path / "out"
    start = time.monotonic()
    run = sweep(spec, out, "--scheduler", silent.address)
    _, err = run.communicate(timeout=60)
    took = time.monotonic() - start
    assert run.returncode == 2 and took < 30, (took, err)
    assert len(err.strip().splitlines()) == 1 and ending(err).startswith(
        f"dressing sweep: error: {silent.address} is not a Dask scheduler"
    )
    assert "no Dask handshake" in err and not out.exists()


@pytest.fixture(params=["an HTTP server", "the dashboard"])
def not_dask(request):
    """The address of a port that answers HTTP, not Dask."""
    if request.param == "an HTTP server":
        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
        threading.Thread(target=server.serve_forever, daemon=True).start()
        yield f"tcp://127.0.0.1:{server.server_address[1]}"
        server.shutdown()
        return
    from distributed import LocalCluster

    with LocalCluster(n_workers=0, processes=False, dashboard_address="127.0.0.1:0") as cluster:
        yield f"tcp://127.0.0.1:{urlsplit(cluster.dashboard_link).port}"


def test_an_http_server_or_the_dashboard_is_no_scheduler(not_dask, spec, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("dressing.experiments.sweep_engines.CONNECT_TIMEOUT", 1.0)
    start = time.monotonic()
    status = main(["sweep", str(spec), "--out", str(tmp_path / "out"), "--scheduler", not_dask, "--quiet"])
    took = time.monotonic() - start
    err = capsys.readouterr().err
    assert status == 2 and took < 5 and not (tmp_path / "out").exists(), err
    assert len(err.strip().splitlines()) == 1
    assert ending(err).startswith(f"dressing sweep: error: {not_dask} is not a Dask scheduler")


def test_a_trial_that_raises_is_a_row_with_its_error_and_the_other_trials_complete(cluster, tmp_path, capsys):
    spec = tmp_path / "raises.toml"
    spec.write_text(RAISES)
    tables = {}
    for engine in (["--scheduler", cluster.scheduler_address], ["--jobs", "2"]):
        out = tmp_path / engine[0].strip("-")
        assert main(["sweep", str(spec), "--out", str(out), "--quiet", *engine]) == SWEEP_FAILED_TRIALS
        err = capsys.readouterr().err
        assert ending(err).startswith("dressing sweep: 2 of 4 trials raised an error")
        assert ending(err).endswith("rerun with --resume --retry-failed")
        tables[engine[0]] = table = pd.read_parquet(out / "table.parquet")
        raised = table[table["sleeve.tilt_stiffness"] == 1e308]
        assert len(raised) == 2 and not raised["dressed"].any()
        assert (raised["failure"] == "raised ZeroDivisionError: float division by zero").all()
        assert raised["steps_above_4n"].isna().all() and raised["mean_force_above_4n"].isna().all()
        ran = table[table["sleeve.tilt_stiffness"] == 0.1]
        assert len(ran) == 2 and (ran["steps_above_4n"] > 0).all() and ran["failure"].str.startswith("time limit").all()
        for row in raised.itertuples():
            summary = json.loads((out / "trials" / trial_file(row, row.fingerprint)).read_text())
            assert summary["error"]["type"] == "ZeroDivisionError" and summary["error"]["config"] == row.fingerprint
            assert "Traceback" in summary["error"]["traceback"]
    pd.testing.assert_frame_equal(tables["--scheduler"], tables["--jobs"])
    out = tmp_path / "jobs"
    stamps = {p: p.stat().st_mtime_ns for p in summaries(out)}
    assert main(["sweep", str(spec), "--out", str(out), "--quiet", "--resume"]) == SWEEP_FAILED_TRIALS
    assert "(0 computed, 4 resumed)" in capsys.readouterr().out  # a failed trial is kept unless asked
    assert main(["sweep", str(spec), "--out", str(out), "--quiet", "--resume", "--retry-failed"]) == 4
    assert "(2 computed, 2 resumed)" in capsys.readouterr().out
    rerun = {p for p in summaries(out) if p.stat().st_mtime_ns != stamps[p]}
    assert len(rerun) == 2 and all("error" in json.loads(p.read_text()) for p in rerun)


def test_ctrl_c_is_one_line_keeps_the_summaries_and_resume_gives_the_uninterrupted_table(spec, uninterrupted, tmp_path):
    out = tmp_path / "out"
    run = sweep(spec, out, "--jobs", "2")
    wait_for_summaries(out, 2, run)
    os.killpg(run.pid, signal.SIGINT)
    _, err = run.communicate(timeout=60)
    kept = len(summaries(out))
    assert run.returncode == SWEEP_INTERRUPTED and len(err.strip().splitlines()) == 1, err
    assert ending(err) == (
        f"dressing sweep: interrupted (Ctrl-C): {kept} of 10 trials kept in {out / 'trials'}; rerun with --resume"
    )
    resumed = run_sweep(spec, out, jobs=2, progress=False, resume=True)
    assert (resumed.resumed, resumed.computed) == (kept, 10 - kept)
    assert_same_table(out, uninterrupted, resumed.table)


def test_a_second_sweep_into_a_folder_in_use_is_refused_and_the_first_s_table_is_untouched(
    spec, uninterrupted, tmp_path, capsys
):
    other = tmp_path / "other.toml"
    other.write_text(SPEC.replace("seeds = [1, 2, 3, 4, 5]", "seeds = [7]"))
    out = tmp_path / "out"
    first = sweep(spec, out, "--jobs", "1")
    wait_for_summaries(out, 1, first)
    lock = (out / ".lock").read_bytes()
    assert f"pid {first.pid} on {socket.gethostname()}".encode() in lock
    for second in (other, spec):
        assert main(["sweep", str(second), "--out", str(out), "--quiet", "--jobs", "1"]) == 2
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and f"{out} is in use by another sweep (pid {first.pid}" in err
    assert (out / ".lock").read_bytes() == lock
    _, err = first.communicate(timeout=120)
    assert first.returncode == 0, err
    assert len(summaries(out)) == 10  # none of the second sweeps' trials
    assert_same_table(out, uninterrupted, pd.read_parquet(out / "table.parquet"))
    assert main(["sweep", str(other), "--out", str(out), "--quiet", "--jobs", "1"]) == 0  # the lock is free again


def test_a_scheduler_without_workers_says_so_every_few_seconds_and_gives_up_after_wait(
    spec, tmp_path, capsys, monkeypatch
):
    from distributed import LocalCluster

    monkeypatch.setattr("dressing.experiments.sweep_engines.REPORT_EVERY", 0.5)
    with LocalCluster(n_workers=0, processes=False, dashboard_address=":0") as empty:
        start = time.monotonic()
        argv = ["sweep", str(spec), "--out", str(tmp_path / "out"), "--quiet", "--wait", "2"]
        assert main([*argv, "--scheduler", empty.scheduler_address]) == 2
        took = time.monotonic() - start
    *waiting, last = capsys.readouterr().err.strip().splitlines()
    assert 2 <= took < 5 and last.startswith(f"dressing sweep: error: the Dask scheduler {empty.scheduler_address}")
    assert "has no worker after 2 s" in last and not (tmp_path / "out").exists()
    assert len(waiting) >= 2 and all(
        line.startswith("dressing sweep: waiting for a Dask worker at") for line in waiting
    )

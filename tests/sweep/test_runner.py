"""Runner on Dask: identical results for any worker count, crash safety, remote scheduler.

Uses the tiny ``selftest`` stage (y = x², optional sleep/raise/kill-self); every process a test
starts is killed by its process group in a ``finally``.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from pathlib import Path

import dask
import pytest

from dipperdyn.sweep import load, parse_spec, run

from .conftest import PY, assert_same_records, cli, kill_tree, start_cli, write_sweep

pytest.importorskip("distributed")


def test_local_cluster_1_and_2_workers_identical(tmp_path, selftest_file):
    f = selftest_file(n=6, extra="")
    s0 = run(f, tmp_path / "serial", workers=0, progress=False)
    s1 = run(f, tmp_path / "w1", workers=1, progress=False)
    s2 = run(f, tmp_path / "w2", workers=2, progress=False)
    assert s0.done == s1.done == s2.done == 6
    assert_same_records(tmp_path / "w1", tmp_path / "w2")
    assert_same_records(tmp_path / "serial", tmp_path / "w2")
    df = load(tmp_path / "w2")
    assert df["worker"].str.startswith("tcp://127.0.0.1:").all()  # loopback only


def test_worker_killed_mid_point(tmp_path):
    """A worker that dies mid-point: the point is retried (kill once) or recorded failed
    (dies every time, after allowed-failures retries); no other point is lost."""
    marks = tmp_path / "marks"
    data = {
        "stage": "selftest",
        "options": {"sleep": 0.2},
        "grid": [
            {"x": [0.0, 1.0, 2.0]},
            {"x": [10.0], "kill": [f"once:{marks}"]},
            {"x": [20.0], "kill": ["always"]},
        ],
    }
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):  # fail fast: 2 deaths
        s = run(parse_spec(data, source="kill.toml"), tmp_path / "out", workers=2, progress=False)
    df = load(tmp_path / "out").set_index("x")
    assert len(df) == 5 and s.done + s.failed == 5
    assert list(marks.iterdir())  # the 'once' point really killed its worker
    assert df.loc[10.0, "status"] == "done" and df.loc[10.0, "y"] == 100.0
    assert df.loc[20.0, "status"] == "failed"
    assert "KilledWorker" in df.loc[20.0, "error"]
    assert (df.loc[[0.0, 1.0, 2.0], "status"] == "done").all()


def _wait_records(out: Path, n: int, proc: subprocess.Popen, timeout: float = 40.0) -> None:
    deadline = time.time() + timeout
    while time.time() < deadline and len(list((out / "records").glob("*.parquet"))) < n:
        time.sleep(0.02)
        assert proc.poll() is None, proc.communicate()


def test_cli_sigkill_ctrl_c_and_resume_equals_uninterrupted(tmp_path, selftest_file):
    f = selftest_file(n=16, sleep=0.1)
    ref = tmp_path / "ref"
    run(f, ref, workers=0, progress=False)  # uninterrupted reference
    out = tmp_path / "out"
    records = lambda: len(list((out / "records").glob("*.parquet")))  # noqa: E731
    # 1. SIGKILL the CLI and its workers (process group): like a power cut
    proc = start_cli("sweep", f, "--out", out, "--workers", "2")
    try:
        _wait_records(out, 4, proc)
    finally:
        kill_tree(proc)
    n1 = records()
    assert 4 <= n1 < 16, n1
    # 2. resume, then Ctrl-C (SIGINT to the whole foreground group, as a terminal does)
    proc = start_cli("sweep", f, "--out", out, "--workers", "1")
    try:
        _wait_records(out, n1 + 2, proc)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=30)
        assert proc.returncode == 130 and "dipperdyn: interrupted" in err, err
    finally:
        kill_tree(proc)
    n2 = records()
    assert n1 + 2 <= n2 < 16, (n1, n2)
    # 3. resume to the end (in process: resuming is the store's job, whatever runs the points)
    r = cli("sweep", f, "--out", out, "--workers", "0", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert f"{16 - n2} computed" in r.stdout and f"{n2} already in the store" in r.stdout
    assert not list(out.rglob(".tmp-*"))
    assert_same_records(ref, out)
    # 4. nothing left to do
    r = cli("sweep", f, "--out", out, "--workers", "0", "--no-progress")
    assert r.returncode == 0 and "0 computed" in r.stdout and "16 already" in r.stdout


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_external_scheduler(tmp_path, selftest_file):
    """`dask scheduler` + `dask worker` as separate processes on loopback; --scheduler uses them."""
    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    common = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    procs = []
    try:
        procs.append(subprocess.Popen(
            [PY, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", str(port),
             "--no-dashboard"], **common))
        procs.append(subprocess.Popen(
            [PY, "-m", "distributed.cli.dask_worker", addr, "--nthreads", "1", "--nworkers", "1",
             "--host", "127.0.0.1", "--no-dashboard", "--local-directory", str(tmp_path / "dw")], **common))
        from distributed import Client

        with Client(addr, timeout="30s") as c:
            c.wait_for_workers(1, timeout=30)
        f = selftest_file(n=4)
        r = cli("sweep", f, "--out", tmp_path / "out", "--scheduler", addr, "--no-progress")
        assert r.returncode == 0, r.stderr
        df = load(tmp_path / "out")
        assert (df["status"] == "done").all() and len(df) == 4
        assert df["worker"].str.startswith("tcp://127.0.0.1:").all()
        for pid in df["point_id"]:  # files travelled back as bytes (no shared directory assumed)
            assert (tmp_path / "out" / "points" / pid / "selftest.txt").is_file()
        # the cluster is still up (we only submitted to it) and --scheduler changes nothing else
        run(f, tmp_path / "local", workers=0, progress=False)
        assert_same_records(tmp_path / "local", tmp_path / "out")
    finally:
        for p in reversed(procs):
            kill_tree(p, sig=signal.SIGTERM)


def test_cli_errors(tmp_path):
    bad = write_sweep(tmp_path / "bad.toml", 'stage = "selftest"\n[axes]\nx = []\n')
    r = cli("sweep", bad, "--out", tmp_path / "o")
    assert r.returncode == 2
    assert r.stderr.strip() == f"dipperdyn: error: {bad}: axis 'x' is an empty list"
    assert not (tmp_path / "o").exists()  # nothing started
    r = cli("sweep", bad, "--out", tmp_path / "o", "--workers", "1", "--scheduler", "tcp://x:1")
    assert r.returncode == 2 and "not allowed with argument" in r.stderr
    ok = write_sweep(tmp_path / "ok.toml", 'stage = "selftest"\n[axes]\nx = [1.0]\n')
    env = dict(os.environ, DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT="1s")  # fail fast
    r = cli("sweep", ok, "--out", tmp_path / "o2", "--scheduler", f"tcp://127.0.0.1:{_free_port()}", env=env)
    assert r.returncode == 2 and "cannot connect to the Dask scheduler" in r.stderr


def test_cli_failed_points_exit_1(tmp_path):
    f = write_sweep(tmp_path / "f.toml", 'stage = "selftest"\n[axes]\nx = [1.0]\nfail = [true, false]\n')
    r = cli("sweep", f, "--out", tmp_path / "o", "--workers", "0", "--no-progress")
    assert r.returncode == 1 and "1 point(s) failed" in r.stderr and "--retry-failed" in r.stderr
    df = load(tmp_path / "o")
    assert df["status"].tolist() == ["failed", "done"]

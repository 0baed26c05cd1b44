"""Where a sweep's trials run: joblib's loky workers on this machine, or a Dask cluster, every wait with a deadline.

:func:`engine` gives :func:`dressing.experiments.sweep.run_sweep` a function
that runs ``{fingerprint: trial}`` and yields each result as it finishes.
On Dask it first checks, each within a deadline, that the address is a Dask
scheduler (a bounded handshake: a port that accepts connections and stays
silent, or answers in another protocol, is no scheduler after
:data:`CONNECT_TIMEOUT`), that it has a worker (waiting up to ``wait``
seconds, with a line every :data:`REPORT_EVERY` s) and that its workers run
this code. While the trials run it ends the sweep with
:class:`SweepInterrupted` when the scheduler is lost, or when no worker has
been alive for ``wait`` seconds.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import contextlib
import logging
import signal
import time
from collections.abc import Callable

CONNECT_TIMEOUT = 10.0
"""How long a sweep tries to reach a Dask scheduler and hear it answer as one, s."""

WORKER_TIMEOUT = 60.0
"""How long a sweep waits for a Dask worker by default, at the start and when every worker is lost, s."""

REPORT_EVERY = 5.0
"""How often a sweep that waits for a Dask worker says so, s."""

POLL = 0.5
"""How often a sweep on Dask looks at its cluster while no trial finishes, s."""


class SweepError(RuntimeError):
    """A sweep that cannot run: a scheduler out of reach, a worker with other code, a folder in use; one line."""


class SweepInterrupted(SweepError):
    """A sweep that stopped before its end: the scheduler or every worker lost; the trials done are kept.

    Attributes
    ----------
    reason : str
        What happened.
    kept, total : int or None
        Trials whose summaries are in the output folder, and the sweep's;
        None until :meth:`counted` sets them.
    """

    def __init__(self, reason: str, kept: int | None = None, total: int | None = None, folder=None):
        self.reason, self.kept, self.total = reason, kept, total
        counts = "" if kept is None else f": {kept} of {total} trials kept in {folder}; rerun with --resume"
        super().__init__(reason + counts)

    def counted(self, kept: int, total: int, folder) -> SweepInterrupted:
        """The same interruption, its message ending with the trials kept in ``folder`` and how to go on."""
        return SweepInterrupted(self.reason, kept, total, folder)


def other_code(theirs: str, ours: str, worker: str = "a worker") -> str:
    """The message for a worker whose :func:`source_fingerprint` differs from this machine's."""
    return (
        f"{worker} runs other code or models (source {theirs}, here {ours}): "
        "install the same commit of dressing on every worker"
    )


@contextlib.contextmanager
def engine(
    jobs: int,
    scheduler: str | None,
    task: Callable,
    fingerprint: Callable[[], str],
    failed: Callable,
    wait: float,
    say: Callable[[str], None],
):
    """A function running ``{fingerprint: trial}`` with ``task`` and yielding its results as they finish.

    Parameters
    ----------
    jobs : int
        Local: joblib's loky, ``jobs`` workers (unused with ``scheduler``).
    scheduler : str or None
        A Dask scheduler's address: its client is connected (and its
        workers' code checked) before anything runs.
    task : callable
        ``task(trial, fingerprint)``, run in a worker
        (:func:`dressing.experiments.sweep.run_task`).
    fingerprint : callable
        Returns the code's fingerprint; run on every Dask worker to compare it with this machine's.
    failed : callable
        ``failed(fingerprint, error)``: the result that stands for a trial
        whose Dask task failed outside ``task`` (its worker died three times
        running it: Dask's ``KilledWorker``).
    wait : float
        How long to wait for a Dask worker, s.
    say : callable
        Takes a line saying what the sweep waits for.

    Raises
    ------
    SweepError
        Before anything runs: the scheduler out of reach or not a scheduler,
        no worker within ``wait``, a worker with other code.
    SweepInterrupted
        While running: the scheduler lost, no worker for ``wait`` s, a local worker killed.
    """
    if scheduler is None:
        yield lambda tasks: _local(jobs, task, tasks)
        return
    _identify(scheduler)
    with _quiet(), _client(scheduler) as client:
        _wait_for_workers(client, scheduler, wait, say)
        ours = fingerprint()
        for worker, theirs in client.run(fingerprint, on_error="return").items():
            if isinstance(theirs, str) and theirs != ours:
                raise SweepError(other_code(theirs, ours, worker))
        yield lambda tasks: _dask(client, scheduler, task, tasks, failed, wait, say)


def _client(scheduler: str):
    """A Dask client of a scheduler :func:`_identify` found."""
    from distributed import Client

    try:
        return Client(scheduler, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError) as err:
        raise SweepError(f"cannot reach the Dask scheduler {scheduler}: {_first_line(err)}") from None


def _leave_ctrl_c_to_the_sweep() -> None:
    """A local worker's start: ignore SIGINT, which a terminal's Ctrl-C sends to the worker too.

    The sweep's own process catches it, says so in one line and stops the
    workers; a worker that caught it as well would print its own traceback.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _local(jobs: int, task: Callable, tasks: dict):
    from joblib import Parallel, delayed, parallel_config
    from joblib.externals.loky.process_executor import TerminatedWorkerError

    try:
        with parallel_config(backend="loky", initializer=_leave_ctrl_c_to_the_sweep):
            results = Parallel(n_jobs=jobs, return_as="generator_unordered")(
                delayed(task)(trial, fp) for fp, trial in tasks.items()
            )
        yield from results
    except TerminatedWorkerError as err:
        raise SweepInterrupted(f"a local worker was killed ({str(err).splitlines()[0]})") from None


async def _ask_identity(address: str):
    """Connect to ``address`` (Dask's comm handshake) and return its answer to ``identity``."""
    from distributed.comm import connect

    comm = await connect(address, timeout=CONNECT_TIMEOUT)
    try:
        await comm.write({"op": "identity", "reply": True})
        return await comm.read()
    finally:
        comm.abort()


def _identify(address: str) -> None:
    """Check that ``address`` is a Dask scheduler, within :data:`CONNECT_TIMEOUT` (and a second).

    ``distributed.Client`` waits for a silent peer's handshake forever: this
    speaks Dask's handshake and asks for the scheduler's identity under one
    deadline, in a thread of its own (so that it also runs under a
    notebook's event loop).

    Raises
    ------
    SweepError
        If the address is malformed, out of reach, silent, or answers as something else.
    """
    from distributed.comm.addressing import parse_address
    from distributed.comm.core import CommClosedError
    from distributed.comm.registry import get_backend

    not_dask = f"{address} is not a Dask scheduler (its address is tcp://HOST:PORT, port 8786 by default)"
    try:
        get_backend(parse_address(address)[0])
    except ValueError as err:
        raise SweepError(f"cannot reach the Dask scheduler {address}: {err}") from None
    deadline = CONNECT_TIMEOUT + 1.0
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        try:
            identity = pool.submit(asyncio.run, asyncio.wait_for(_ask_identity(address), deadline)).result()
        except TimeoutError:
            raise SweepError(f"{not_dask}: it gave no Dask handshake within {deadline:.0f} s") from None
        except CommClosedError:
            raise SweepError(f"{not_dask}: it closed the connection without a Dask handshake") from None
        except OSError as err:
            raise SweepError(f"cannot reach the Dask scheduler {address}: {_first_line(err)}") from None
        except Exception as err:
            raise SweepError(f"{not_dask}: its answer is no Dask message ({_first_line(err)})") from None
    if not isinstance(identity, dict) or identity.get("type") != "Scheduler":
        what = identity.get("type") if isinstance(identity, dict) else type(identity).__name__
        raise SweepError(f"{not_dask}: it answered as {what!r}")


def _first_line(err: BaseException) -> str:
    return str(err).splitlines()[0] if str(err).strip() else type(err).__name__


@contextlib.contextmanager
def _quiet():
    """Dask's own log lines held back while a sweep's client runs: the sweep says what happens, in one line.

    Dask's logging configuration gives some of its loggers their own level
    (``distributed.client``), so each is raised, and restored after.
    """
    loggers = [logging.getLogger("distributed")] + [
        logger
        for name, logger in logging.root.manager.loggerDict.items()
        if name.startswith("distributed.") and isinstance(logger, logging.Logger)
    ]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL + 1)
    try:
        yield
    finally:
        for logger, level in zip(loggers, levels):
            logger.setLevel(level)


def _wait_for_workers(client, scheduler: str, wait: float, say):
    """Wait up to ``wait`` s for the cluster's first worker, with a line every :data:`REPORT_EVERY` s."""
    start = time.monotonic()
    while True:
        left = wait - (time.monotonic() - start)
        try:
            client.wait_for_workers(1, timeout=max(min(REPORT_EVERY, left), 0.01))
            return
        except TimeoutError:
            waited = time.monotonic() - start
            if waited >= wait:
                raise SweepError(
                    f"the Dask scheduler {scheduler} has no worker after {wait:.0f} s: start one "
                    f"(dask worker {scheduler}) or give --wait more seconds"
                ) from None
            say(f"waiting for a Dask worker at {scheduler} ({waited:.0f} of {wait:.0f} s)")


def _dask(client, scheduler: str, task: Callable, tasks: dict, failed: Callable, wait: float, say):
    """Submit every trial and yield results as they finish, watching the scheduler and the workers."""
    from distributed import wait as wait_for_any
    from distributed.client import FuturesCancelledError

    futures = {client.submit(task, trial, fp, key=f"trial-{fp}", pure=False): fp for fp, trial in tasks.items()}
    pending, alone, next_line = set(futures), None, 0.0
    while pending:
        try:
            with client.as_current():
                finished, pending = wait_for_any(pending, timeout=POLL, return_when="FIRST_COMPLETED")
        except TimeoutError:
            finished = ()
        except FuturesCancelledError:
            raise SweepInterrupted(f"lost the connection to the Dask scheduler {scheduler}") from None
        for future in finished:
            if future.status == "error":
                yield failed(futures[future], future.exception())
                continue
            try:
                yield future.result(timeout=CONNECT_TIMEOUT)
            except TimeoutError:
                pending.add(future)
        if finished:
            continue
        try:
            workers = len(client.sync(client.scheduler.ncores, callback_timeout=CONNECT_TIMEOUT))
        except (OSError, TimeoutError):
            raise SweepInterrupted(f"lost the connection to the Dask scheduler {scheduler}") from None
        now = time.monotonic()
        alone = None if workers else alone or now
        if alone is None:
            continue
        if now - alone >= wait:
            raise SweepInterrupted(f"every Dask worker at {scheduler} was lost and none came back in {wait:.0f} s")
        if now >= next_line:
            say(f"no Dask worker is alive at {scheduler}: waiting for one ({now - alone:.0f} of {wait:.0f} s)")
            next_line = now + REPORT_EVERY

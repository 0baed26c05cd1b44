"""The one sweep engine: a spec's trials, on this machine or on a Dask cluster, into one table.

Every study runs here: the V-D run of ``dressing reproduce``
(:func:`dressing.experiments.generalizability.vd_spec`), the benchmarks'
sweeps and your own (``dressing sweep SPEC.toml``). :func:`run_sweep` runs
every trial of a spec (:mod:`dressing.experiments.sweep_spec`) with joblib's
loky workers (``jobs``) or on a Dask distributed cluster
(``scheduler="tcp://HOST:PORT"``; every worker needs this package, the same
commit, installed from a clone, since the trials read ``data/models``;
:mod:`dressing.experiments.sweep_engines`, where every wait has a deadline).
Each trial runs with one BLAS thread, so both engines give the same values.
One sweep at a time writes into a folder: a second one is refused
(:func:`dressing.experiments.sweep_folder.folder_lock`).

Into ``out``:

* ``trials/<scenario>__<method>__s<seed>__<fingerprint>.json``: each trial's
  summary (:func:`trial_summary`), written atomically as it arrives. The
  fingerprint covers the trial's full configuration (the grid's values
  applied), scenario, method, perturbation, seed, the package's source and
  the models. A sweep recomputes every trial unless told to resume
  (``resume=True``, for an interrupted run): then it keeps the summaries
  already there and runs the rest (and those of trials that raised only with
  ``retry_failed=True``).
* A trial that raises does not end the sweep: its summary
  (:func:`failure_summary`) records the error, and its row has ``dressed``
  false, ``failure`` ``"raised TYPE: MESSAGE"`` and no measurements (NaN).
* ``table.parquet`` and ``table.csv`` (the same, for spreadsheets), replaced
  together once every trial is done: one row per trial; with a ``[sample]``,
  ``world`` and the sampled fields first, then the spec's grid fields (in
  its order), then ``scenario``, ``method``, ``perturbation``, ``k``,
  ``seed``, every scalar of the summary (``dressed``, ``failure``, the
  metrics of :meth:`TrialResult.metrics` and the rest; nested ones as
  ``tracking_error_m.elbow``), the trial's ``fingerprint``, and what made the
  table: ``spec_fingerprint`` (:func:`spec_fingerprint`) and ``source``
  (:func:`source_fingerprint`), the same on every row.

:func:`compare` runs the rank-sum tests of ``dressing reproduce`` within
each grid cell.
"""

from __future__ import annotations

import hashlib
import io
import json
import sys
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from scipy.stats import ranksums
from threadpoolctl import threadpool_limits

from dressing.atomic import atomic_write
from dressing.events import EventKind
from dressing.experiments.comparisons import METRICS, method_pairs
from dressing.experiments.hierarchical_control import force_peaks
from dressing.experiments.modeling import MODEL_DIR
from dressing.experiments.sweep_engines import WORKER_TIMEOUT, SweepInterrupted, engine, other_code
from dressing.experiments.sweep_engines import SweepError as SweepError
from dressing.experiments.sweep_folder import folder_lock, replace_together
from dressing.experiments.sweep_spec import SweepSpec, SweepTrial, load_spec
from dressing.experiments.trial import run_trial
from dressing.experiments.trial_result import TrialResult
from dressing.methods import ALL_METHODS

if TYPE_CHECKING:  # pandas is imported where a table is made: a worker running trials does without it
    import pandas as pd

IDENTITY = ("scenario", "method", "perturbation", "k", "seed", "config", "events", "error")
"""Keys of a trial's summary that say which trial it is (or list its events, or its error), not what it measured."""

RENAMED = {"success": "dressed"}
"""Summary keys the table names otherwise."""


class SweepRun(NamedTuple):
    """What :func:`run_sweep` did.

    Attributes
    ----------
    table : DataFrame
        :func:`make_table`.
    computed, resumed : int
        Trials computed, and kept from an earlier run.
    summaries : list of dict
        Each row's trial summary (:func:`trial_summary` and the trial's
        identity), events included, in the table's order.
    failed : int
        Rows whose trial raised (:func:`failure_summary`).
    """

    table: pd.DataFrame
    computed: int
    resumed: int
    summaries: list[dict]
    failed: int = 0


LEFT_OUT_EVENTS = (EventKind.PUSH_START, EventKind.PUSH_END, EventKind.CONTROLLER)
"""Events a trial's summary leaves out: many per trial, and read from the trial's full record when needed."""


def _hash_sources(digest):
    """Feed the source of the ``dressing`` package and the scenario models in ``data/models`` to ``digest``."""
    package = Path(__file__).resolve().parents[1]
    for path in sorted(package.rglob("*.py")) + sorted(MODEL_DIR.glob("*.npz")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest


def source_fingerprint() -> str:
    """A short hash of the ``dressing`` package's source and the scenario models: the code a trial runs."""
    return _hash_sources(hashlib.sha256()).hexdigest()[:16]


def trial_summary(result: TrialResult) -> dict:
    """What a sweep keeps of a trial: success, duration, every metric of :meth:`TrialResult.metrics` and more.

    Also the number of force peaks (:func:`force_peaks`), the estimate's RMSE
    against the true contact force, N, the median distance from the believed
    to the true elbow and shoulder, m (None without belief samples), and the
    events but :data:`LEFT_OUT_EVENTS`.
    """
    return {
        "success": bool(result.success),
        "failure": result.failure,
        "duration_s": result.duration,
        **result.metrics(),
        "force_peaks": int(force_peaks(result).size),
        "force_tracking_rmse_n": result.force_tracking_rmse(),
        "tracking_error_m": {
            joint: float(np.median(e)) if e.size else None for joint, e in result.tracking_errors().items()
        },
        "events": [e for e in result.events if e["kind"] not in LEFT_OUT_EVENTS],
    }


def load_summary(path: Path, fingerprint: str) -> dict | None:
    """A trial summary if the file holds one run with ``fingerprint``; None if missing, unreadable or stale."""
    try:
        summary = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(summary, dict) or summary.get("config") != fingerprint:
        return None
    return summary


def progress_bar(show: bool, **options):
    """A tqdm progress bar, or a silent one: ``tqdm.auto`` (a widget in a notebook) only when shown.

    ``tqdm.auto`` warns at import in a notebook without ipywidgets, so a
    hidden bar is plain :class:`tqdm.tqdm` with ``disable=True``.
    """
    if show:
        from tqdm.auto import tqdm
    else:
        from tqdm import tqdm
    return tqdm(disable=not show, **options)


def trial_fingerprint(trial: SweepTrial, source: str) -> str:
    """A short hash of everything a trial's result depends on; ``source``: :func:`source_fingerprint`."""
    what = [source, trial.scenario, trial.method, trial.perturbation, trial.seed, repr(trial.config)]
    return hashlib.sha256(json.dumps(what).encode()).hexdigest()[:16]


def trial_file(trial: SweepTrial, fingerprint: str) -> str:
    """The name of a trial's summary in ``out/trials``."""
    return f"{trial.scenario}__{trial.method}__s{trial.seed}__{fingerprint}.json"


def _head(trial: SweepTrial, fingerprint: str) -> dict:
    """The keys of a summary that say which trial it is."""
    return {
        "scenario": trial.scenario,
        "method": trial.method,
        "perturbation": trial.perturbation,
        "k": trial.k,
        "seed": trial.seed,
        "config": fingerprint,
    }


def failure_summary(trial: SweepTrial, fingerprint: str, error: BaseException) -> dict:
    """The summary of a trial that raised: not dressed, its error, no measurements.

    Returns
    -------
    dict
        The trial's identity, ``success`` False, ``failure`` ``"raised TYPE:
        MESSAGE"`` (the message's first line), ``error`` (``type``,
        ``message``, ``config``: the configuration's fingerprint, and
        ``traceback``) and no events.
    """
    message, name = str(error), type(error).__name__
    lines = message.strip().splitlines()
    return {
        **_head(trial, fingerprint),
        "success": False,
        "failure": f"raised {name}: {lines[0]}" if lines else f"raised {name}",
        "error": {
            "type": name,
            "message": message,
            "config": fingerprint,
            "traceback": "".join(traceback.format_exception(error)),
        },
        "events": [],
    }


def run_task(trial: SweepTrial, fingerprint: str) -> tuple[str, str, dict]:
    """Run one trial (in a worker), with one BLAS thread; a trial that raises gives :func:`failure_summary`.

    Returns
    -------
    fingerprint : str
        The trial's, as given.
    source : str
        The worker's :func:`source_fingerprint`, to check it runs this code.
    summary : dict
        Scenario, method, perturbation, k, seed, the fingerprint
        (``config``) and :func:`trial_summary`.
    """
    try:
        with threadpool_limits(limits=1):
            result = run_trial(trial.scenario, trial.method, trial.perturbation, trial.seed, trial.config)
        summary = {**_head(trial, fingerprint), **trial_summary(result)}
    except Exception as error:
        summary = failure_summary(trial, fingerprint, error)
    return fingerprint, source_fingerprint(), summary


def spec_fingerprint(spec: SweepSpec, source: str | None = None) -> str:
    """A short hash of a spec's rows, in order: each one's cell and :func:`trial_fingerprint` (with ``source``).

    Two specs that run the same trials under the same columns share it; the
    table records it in ``spec_fingerprint``. ``source`` defaults to
    :func:`source_fingerprint`.
    """
    source = source_fingerprint() if source is None else source
    rows = spec.rows()
    return _rows_fingerprint(rows, [trial_fingerprint(row, source) for row in rows])


def _rows_fingerprint(rows: list[SweepTrial], fingerprints: list[str]) -> str:
    """:func:`spec_fingerprint` of the rows with their trial fingerprints."""
    what = [[row.cell, fp] for row, fp in zip(rows, fingerprints)]
    return hashlib.sha256(json.dumps(what).encode()).hexdigest()[:16]


def _say(line: str) -> None:
    from tqdm import tqdm

    tqdm.write(line, file=sys.stderr)


def run_sweep(
    spec: SweepSpec | str | Path,
    out: str | Path,
    jobs: int = -1,
    scheduler: str | None = None,
    progress: bool = True,
    resume: bool = False,
    retry_failed: bool = False,
    wait: float | None = None,
    say: Callable[[str], None] = _say,
) -> SweepRun:
    """Run (or resume) a sweep and write its table.

    Parameters
    ----------
    spec : SweepSpec or path
        A spec, or its TOML file (:func:`load_spec`).
    out : path
        Output folder, created once the spec is read and the cluster reached,
        and locked while the sweep runs.
    jobs : int
        Local loky workers; -1 (default) uses every core. Unused with ``scheduler``.
    scheduler : str, optional
        A Dask scheduler's address, ``tcp://HOST:PORT``: run the trials on its workers.
    progress : bool
        Show a tqdm progress bar over the trials.
    resume : bool
        Keep the summaries in ``out/trials`` of trials with the same
        fingerprint; by default every trial is computed.
    retry_failed : bool
        With ``resume``, run again the trials whose kept summary records an error.
    wait : float, optional
        How long to wait for a Dask worker, at the start and whenever none
        is alive, s; default :data:`~dressing.experiments.sweep_engines.WORKER_TIMEOUT`.
    say : callable
        Takes each line saying what the sweep waits for; default: stderr.

    Returns
    -------
    SweepRun
        The table (:func:`make_table`); trials computed and resumed (rows
        that share a trial, with the same configuration, share its run); the
        summaries; the rows whose trial raised.

    Raises
    ------
    SpecError
        For a bad spec file, before anything is written.
    SweepError
        Before anything runs: the scheduler out of reach or no scheduler, no
        worker, a worker with other code, ``out`` in use by another sweep.
    SweepInterrupted
        A :class:`SweepError` once trials ran: the scheduler lost, no worker
        alive for ``wait`` s, a worker with other code joined, a local
        worker killed. The finished trials' summaries are kept for ``resume``.
    """
    spec = spec if isinstance(spec, SweepSpec) else load_spec(spec)
    out = Path(out)
    source = source_fingerprint()
    rows = spec.rows()
    fingerprints = [trial_fingerprint(row, source) for row in rows]
    trials = dict(zip(fingerprints, rows))
    wait = WORKER_TIMEOUT if wait is None else wait

    def failed(fp, error):
        return fp, source, failure_summary(trials[fp], fp, error)

    with engine(jobs, scheduler, run_task, source_fingerprint, failed, wait, say) as run, folder_lock(out):
        folder = out / "trials"
        folder.mkdir(parents=True, exist_ok=True)
        done = {fp: _kept(folder, t, fp, resume, retry_failed) for fp, t in trials.items()}
        todo = {fp: trials[fp] for fp, summary in done.items() if summary is None}
        try:
            with progress_bar(progress, total=len(trials), initial=len(trials) - len(todo), desc="trials") as bar:
                for fp, theirs, summary in run(todo) if todo else ():
                    if theirs != source:
                        raise SweepInterrupted(other_code(theirs, source))
                    with atomic_write(folder / trial_file(trials[fp], fp)) as stream:
                        stream.write(json.dumps(summary, indent=1).encode())
                    done[fp] = summary
                    bar.update()
        except SweepInterrupted as err:
            raise err.counted(sum(s is not None for s in done.values()), len(trials), folder) from None
        summaries = [done[fp] for fp in fingerprints]
        table = make_table(rows, summaries, fingerprints, _rows_fingerprint(rows, fingerprints), source)
        write_table(table, out)
    failures = sum("error" in summary for summary in summaries)
    return SweepRun(table, len(todo), len(trials) - len(todo), summaries, failures)


def _kept(folder: Path, trial: SweepTrial, fingerprint: str, resume: bool, retry_failed: bool) -> dict | None:
    """The summary a resumed sweep keeps of a trial, or None to run it."""
    summary = load_summary(folder / trial_file(trial, fingerprint), fingerprint) if resume else None
    return None if summary is not None and retry_failed and "error" in summary else summary


def stored_summaries(spec: SweepSpec, out: str | Path) -> list[dict | None]:
    """Each row's summary in ``out/trials`` if this code ran it with this configuration (what ``resume`` keeps).

    None for a row whose summary is missing, unreadable or stale: e.g. to
    read a committed run only while it is current.
    """
    source, folder = source_fingerprint(), Path(out) / "trials"
    rows = spec.rows()
    fingerprints = [trial_fingerprint(row, source) for row in rows]
    return [load_summary(folder / trial_file(row, fp), fp) for row, fp in zip(rows, fingerprints)]


def _columns(summary: dict, prefix: str = "") -> dict:
    """A summary's measurements as table columns: every entry but :data:`IDENTITY`, nested ones flattened."""
    columns = {}
    for key, value in summary.items():
        if prefix or key not in IDENTITY:
            name = prefix + RENAMED.get(key, key)
            columns.update(_columns(value, name + ".") if isinstance(value, dict) else {name: value})
    return columns


def make_table(
    rows: list[SweepTrial], summaries: list[dict], fingerprints: list[str], spec: str, source: str
) -> pd.DataFrame:
    """One row per trial: its cell, scenario, method, perturbation, k, seed, measurements, fingerprints.

    The measurements are read from each summary generically (:func:`_columns`):
    a metric :meth:`TrialResult.metrics` gains is a column. They come in the
    order of the first trial that did not raise; a trial that raised has
    none of them (NaN). ``spec`` and ``source`` fill the last two columns,
    ``spec_fingerprint`` and ``source``.
    """
    import pandas as pd

    records = [
        {
            **dict(row.cell),
            "scenario": row.scenario,
            "method": row.method,
            "perturbation": row.perturbation or "none",
            "k": row.k,
            "seed": row.seed,
            **_columns(summary),
            "fingerprint": fp,
            "spec_fingerprint": spec,
            "source": source,
        }
        for row, summary, fp in zip(rows, summaries, fingerprints)
    ]
    ran_first = sorted(range(len(records)), key=lambda i: "error" in summaries[i])
    columns = list(dict.fromkeys(key for i in ran_first for key in records[i]))
    return pd.DataFrame(records, columns=columns)


def write_table(table: pd.DataFrame, out: str | Path) -> tuple[Path, Path]:
    """Write ``out/table.parquet`` and ``out/table.csv`` from the same rows, replaced together; returns their paths."""
    parquet, csv = Path(out) / "table.parquet", Path(out) / "table.csv"
    stream = io.BytesIO()
    table.to_parquet(stream, index=False)
    replace_together({parquet: stream.getvalue(), csv: table.to_csv(index=False).encode()})
    return parquet, csv


def grid_columns(table: pd.DataFrame) -> list[str]:
    """The cell's columns in a sweep's table (``world``, the sampled fields, the grid's): those before ``scenario``."""
    return list(table.columns[: list(table.columns).index("scenario")])


def trial_summaries(out: str | Path, table: pd.DataFrame) -> list[dict]:
    """The summaries in ``out/trials`` of the table's rows (events included).

    They are what :func:`dressing.experiments.generalizability.sweep_figures`
    takes: e.g. the V-D figures of one grid cell.
    """
    folder = Path(out) / "trials"
    return [
        json.loads((folder / trial_file(row, row.fingerprint)).read_text()) for row in table.itertuples(index=False)
    ]


def _hashable(value):
    """A table's value as a group key: a list (a tuple field's value; an array once read back) as a tuple."""
    if isinstance(value, str) or not hasattr(value, "__iter__"):
        return value
    return tuple(_hashable(v) for v in value)


def compare(table: pd.DataFrame, by=None, metric=METRICS) -> pd.DataFrame:
    """The rank-sum tests of ``dressing reproduce`` between methods, within each group of rows.

    The pairs of :func:`dressing.experiments.comparisons.method_pairs`
    (proposed against each ablation, each of ours against proposed) that the
    group holds; two-sided Wilcoxon rank-sum (:func:`scipy.stats.ranksums`)
    over the group's trials, a trial without the value (None) left out.

    Parameters
    ----------
    table : DataFrame
        A sweep's table (:func:`run_sweep`, or read back with ``pandas.read_parquet``).
    by : str or list of str, optional
        The columns whose values make a group; default the grid's fields
        (:func:`grid_columns`), so each grid cell. ``[]``: all rows.
    metric : str or sequence of str
        Columns to test; default Fig 6's two, ``mean_force_above_4n`` and ``steps_above_4n``.

    Returns
    -------
    DataFrame
        One row per group, metric and pair: the ``by`` columns, ``metric``,
        ``method``, ``other``, ``n`` and ``n_other`` (trials), ``median``
        and ``median_other``, ``p``.
    """
    import pandas as pd

    by = grid_columns(table) if by is None else [by] if isinstance(by, str) else list(by)
    metrics = [metric] if isinstance(metric, str) else list(metric)
    missing = [c for c in [*by, *metrics, "method"] if c not in table.columns]
    if missing:
        raise KeyError(f"the table has no column {', '.join(missing)}; its columns are {', '.join(table.columns)}")
    keys = [table[column].map(_hashable) for column in by]
    groups = table.groupby(keys, sort=False, dropna=False) if by else [((), table)]
    out = []
    for key, group in groups:
        present = [m for m in ALL_METHODS if m in set(group["method"])]
        for name in metrics:
            values = {m: group.loc[group["method"] == m, name].dropna().astype(float) for m in present}
            for method, other in method_pairs(present):
                a, b = values[method], values[other]
                out.append(
                    {
                        **dict(zip(by, key)),
                        "metric": name,
                        "method": method,
                        "other": other,
                        "n": len(a),
                        "n_other": len(b),
                        "median": a.median(),
                        "median_other": b.median(),
                        "p": float(ranksums(a, b).pvalue) if len(a) and len(b) else float("nan"),
                    }
                )
    return pd.DataFrame(out)

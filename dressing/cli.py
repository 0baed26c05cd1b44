"""The ``dressing`` command line."""

from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path

from dressing.events import EventKind
from dressing.experiments.sweep_engines import WORKER_TIMEOUT
from dressing.methods import ALL_METHODS
from dressing.sim.human.motion import PERTURBATIONS
from dressing.sim.human.scenarios import SCENARIOS

REFERENCE_FLAG = Path("<committed reference>")

SHOWN_EVENTS = (
    EventKind.PHASE,
    EventKind.PERTURBATION,
    EventKind.RETARGET,
    EventKind.RETARGET_FAILED,
    EventKind.STALLED,
)
"""The events ``dressing trial`` prints."""

SWEEP_INTERRUPTED = 3
"""``dressing sweep``'s exit status when it stopped part-way: Ctrl-C, the Dask scheduler or every worker lost."""

SWEEP_FAILED_TRIALS = 4
"""``dressing sweep``'s exit status when it finished but some trials raised (their rows record the error)."""

SWEEP_ENDINGS = f"""\
exit status:
  0  every trial ran; OUT/table.parquet and OUT/table.csv are written
  2  bad input, nothing run: a bad spec or option, an address that is no Dask scheduler, no worker within
     --wait, a worker with other code, OUT in use by another sweep
  {SWEEP_INTERRUPTED}  interrupted (Ctrl-C, the scheduler or every worker lost, a worker with other code joined):
     the finished trials are kept in OUT/trials; rerun with --resume
  {SWEEP_FAILED_TRIALS}  finished, but some trials raised: the table has their rows (failure "raised TYPE: MESSAGE",
     no metrics); fix the cause, then rerun with --resume --retry-failed
"""


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``dressing`` console script.

    Returns the exit status: 0 on success, 1 for a trial that did not dress
    the arm, 2 for bad arguments or a file that could not be read or written
    (one line on stderr naming it; nothing is left half-written). ``dressing
    sweep`` also ends with :data:`SWEEP_INTERRUPTED` or :data:`SWEEP_FAILED_TRIALS`.
    """
    parser = argparse.ArgumentParser(prog="dressing", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    rep = commands.add_parser("reproduce", help="regenerate the paper's figures and statistics")
    rep.set_defaults(handler=_reproduce)
    rep.add_argument("--out", type=Path, default=Path("figures"), help="output folder (default: figures/)")
    rep.add_argument("--jobs", type=int, default=-1, help="parallel trials of the V-D sweep (default: all cores)")
    rep.add_argument("--quick", action="store_true", help="a small smoke version")
    rep.add_argument(
        "--resume",
        action="store_true",
        help="keep the V-D trial summaries an interrupted run left in OUT/trials (default: compute every trial)",
    )
    rep.add_argument(
        "--compare",
        nargs="?",
        type=Path,
        const=REFERENCE_FLAG,
        metavar="RESULTS.json",
        help="afterwards, set the run's results against a reference run's (default: the committed "
        "figures/results.json) and write OUT/comparison.md",
    )
    rec = commands.add_parser(
        "record",
        help="record a simulated user's random arm postures (Section IV-A)",
        description="Record a simulated user moving the arm at random, as the skeleton "
        "camera sees it, to a dressing-postures .npz file. With --all, record "
        "every dataset the experiments use (data/README.md).",
    )
    rec.set_defaults(handler=_record)
    rec.add_argument("--user", help="user1, user2, user3 or user4")
    rec.add_argument(
        "--scenario", "--condition", dest="condition", help="the limitation: healthy, elbow, shoulder or elbow+shoulder"
    )
    rec.add_argument("--samples", type=int, help="number of postures")
    rec.add_argument("--seed", type=int, help="random seed (same seed, same recording)")
    rec.add_argument("-o", "--out", type=Path, help="output .npz file; with --all, the output folder (default: data/)")
    rec.add_argument("--all", action="store_true", help="record every dataset of data/ with its fixed seed")
    fit = commands.add_parser(
        "fit",
        help="fit a user model (GP-LVM + KDE, Section IV-B) to recorded postures",
        description="Fit a user model (sparse GP-LVM, KDE and latent grid, Section IV-B) "
        "to a dressing-postures .npz file and save it as a dressing.user_model "
        ".npz file. With --all, fit the model of every dressing scenario of "
        "Section V-D on its recording in data/ into data/models/<scenario>.npz "
        "(data/README.md).",
    )
    fit.set_defaults(handler=_fit)
    fit.add_argument("data", nargs="?", type=Path, help="input posture file (dressing-postures .npz)")
    fit.add_argument(
        "-o", "--out", type=Path, help="output model file (.npz); with --all, the output folder (default: data/models/)"
    )
    fit.add_argument("--seed", type=int, help="random seed of the fit (default: 0; same seed, same model)")
    fit.add_argument("--num-inducing", type=int, help="inducing points of the sparse GP (default: 50)")
    fit.add_argument("--max-iters", type=int, help="optimiser evaluations of the GP-LVM bound (default: 200)")
    fit.add_argument("--grid-side", type=int, help="latent grid of grid-side**2 points (default: 100)")
    fit.add_argument(
        "--all", action="store_true", help="fit the six dressing scenarios' models from data/ into data/models/"
    )
    tri = commands.add_parser(
        "trial",
        help="run one dressing trial on the simulated user (Sections IV-A, V-C)",
        description="Dress one simulated user once and print what the paper measures: "
        "success, duration, the peak force and Fig 6's metrics, the estimate's "
        "error against the true contact force, and the events.",
    )
    tri.set_defaults(handler=_trial)
    tri.add_argument(
        "--scenario", required=True, choices=tuple(SCENARIOS), metavar="SCENARIO", help=f"one of {', '.join(SCENARIOS)}"
    )
    tri.add_argument(
        "--method",
        required=True,
        choices=ALL_METHODS,
        help="the paper's three methods, or tracking (ours, beyond the paper)",
    )
    tri.add_argument("--seed", type=int, required=True, help="random seed (same seed, same trial)")
    tri.add_argument(
        "--perturbation",
        default="move_to_fixed",
        choices=(*PERTURBATIONS, "none"),
        help="the user's sudden move (default move_to_fixed, the V-C move), or none",
    )
    tri.add_argument("--render", type=Path, metavar="FILE.gif", help="also write an animation of the trial")
    tri.add_argument("--json", type=Path, metavar="FILE.json", help="also write the full trial record")
    swe = commands.add_parser(
        "sweep",
        help="run your own study: a grid of trials from one spec file into one table",
        description=textwrap.fill(
            "Run every trial of a spec (scenarios, methods, seeds and a grid over any TrialConfig field by "
            "its dotted name, and worlds drawn at random in [sample]; docs/your_own_study.md) on this "
            "machine or on a Dask cluster, into OUT/table.parquet and OUT/table.csv, one row per trial; "
            "the trials' summaries go to OUT/trials/. One sweep at a time writes into OUT.",
            100,
        ),
        epilog=SWEEP_ENDINGS,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    swe.set_defaults(handler=_sweep)
    swe.add_argument("spec", type=Path, metavar="SPEC.toml", help="the spec file (examples in sweeps/)")
    swe.add_argument("--out", type=Path, required=True, help="output folder")
    engine = swe.add_mutually_exclusive_group()
    engine.add_argument("--jobs", type=int, default=-1, help="parallel trials on this machine (default: all cores)")
    engine.add_argument(
        "--scheduler", metavar="tcp://HOST:PORT", help="run the trials on the workers of this Dask scheduler"
    )
    swe.add_argument(
        "--resume",
        action="store_true",
        help="keep the trial summaries of the same trials and code in OUT/trials (default: compute every trial)",
    )
    swe.add_argument(
        "--retry-failed", action="store_true", help="with --resume, run again the trials whose summary records an error"
    )
    swe.add_argument(
        "--wait",
        type=float,
        metavar="SECONDS",
        help=f"how long to wait for a Dask worker, at the start and when none is alive (default {WORKER_TIMEOUT:.0f})",
    )
    swe.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    try:
        return args.handler(commands.choices[args.command], args)
    except OSError as err:
        where = err.filename if err.filename is not None else "a file"
        print(f"dressing {args.command}: error: {where}: {err.strerror or err}", file=sys.stderr)
        return 2


def _record(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``dressing record``: one recording, or ``--all`` the datasets of ``data/``."""
    from dressing.postures import DATA_DIR, save_postures
    from dressing.sim.human.recording import record_datasets, record_postures

    if args.all:
        for path in record_datasets(args.out or DATA_DIR, progress=True):
            print(f"wrote {path}")
        return 0
    needed = {
        "--user": args.user,
        "--scenario": args.condition,
        "--samples": args.samples,
        "--seed": args.seed,
        "-o": args.out,
    }
    missing_options = [name for name, value in needed.items() if value is None]
    if missing_options:
        parser.error(f"missing {', '.join(missing_options)} (or use --all)")
    try:
        recording = record_postures(args.user, args.condition, args.samples, args.seed)
        path = save_postures(args.out, recording)
    except ValueError as err:
        parser.error(str(err))
    print(f"wrote {path}: {len(recording)} postures of {recording.metadata['scenario']}, seed {args.seed}")
    return 0


def _reproduce(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``dressing reproduce``: every experiment into ``--out``, then optionally the comparison."""
    import json
    import time

    from dressing.atomic import atomic_write
    from dressing.experiments.reproduce import (
        REFERENCE,
        compare_results,
        comparison_markdown,
        reproduce,
    )
    from dressing.experiments.sweep import SweepError, SweepInterrupted

    if args.jobs == 0 or args.jobs < -1:
        parser.error(f"--jobs must be a positive number of workers or -1 (all cores), got {args.jobs}")
    reference = None
    if args.compare is not None:
        source = REFERENCE if args.compare == REFERENCE_FLAG else args.compare
        try:
            reference = json.loads(source.read_text())
        except ValueError as err:
            parser.error(f"{source}: not a results.json file ({err})")
    start = time.perf_counter()
    try:
        written, results = reproduce(args.out, jobs=args.jobs, quick=args.quick, resume=args.resume)
    except SweepInterrupted as err:
        print(f"dressing reproduce: {err}", file=sys.stderr)
        return SWEEP_INTERRUPTED
    except SweepError as err:
        print(f"dressing reproduce: error: {err}", file=sys.stderr)
        return 2
    for path in written:
        print(f"wrote {path}")
    print((args.out / "results.md").read_text())
    print(f"wall time {time.perf_counter() - start:.0f} s")
    if reference is not None:
        kind = {True: "quick run", False: "full run"}
        try:
            checks = compare_results(results, reference)
        except (KeyError, TypeError) as err:
            parser.error(f"{source}: not a results.json of this version (no {err})")
        table = comparison_markdown(checks, kind[results["quick"]], kind[reference.get("quick", False)])
        path = args.out / "comparison.md"
        with atomic_write(path) as stream:
            stream.write(table.encode())
        print(table)
        print(f"wrote {path}")
    return 0


def _sweep(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``dressing sweep``: a spec's trials into ``--out``; every ending but success is one line (``SWEEP_ENDINGS``)."""
    from dressing.experiments.sweep import SweepError, SweepInterrupted, run_sweep, stored_summaries
    from dressing.experiments.sweep_spec import SpecError, load_spec

    if args.jobs == 0 or args.jobs < -1:
        parser.error(f"--jobs must be a positive number of workers or -1 (all cores), got {args.jobs}")
    if args.retry_failed and not args.resume:
        parser.error("--retry-failed goes with --resume: without it every trial runs anyway")
    if args.wait is not None and not args.wait > 0:
        parser.error(f"--wait must be a positive number of seconds, got {args.wait}")

    def say(line: str) -> None:
        from tqdm import tqdm

        tqdm.write(f"dressing sweep: {line}", file=sys.stderr)

    spec = None
    try:
        spec = load_spec(args.spec)
        run = run_sweep(
            spec,
            args.out,
            jobs=args.jobs,
            scheduler=args.scheduler,
            progress=not args.quiet,
            resume=args.resume,
            retry_failed=args.retry_failed,
            wait=args.wait,
            say=say,
        )
    except SweepInterrupted as err:
        print(f"dressing sweep: {err}", file=sys.stderr)
        return SWEEP_INTERRUPTED
    except (SpecError, SweepError) as err:
        print(f"dressing sweep: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        if spec is None:
            print("dressing sweep: interrupted (Ctrl-C) before any trial ran", file=sys.stderr)
        else:
            kept = sum(summary is not None for summary in stored_summaries(spec, args.out))
            print(
                f"dressing sweep: interrupted (Ctrl-C): {kept} of {len(spec.rows())} trials kept in "
                f"{args.out / 'trials'}; rerun with --resume",
                file=sys.stderr,
            )
        return SWEEP_INTERRUPTED
    table = run.table
    print(
        f"wrote {args.out / 'table.parquet'} and {args.out / 'table.csv'}: {len(table)} trials "
        f"({run.computed} computed, {run.resumed} resumed)"
    )
    cells = [*(axis.name for axis in spec.grid), "method"]
    dressed = table.groupby([table[c].astype(str) for c in cells], sort=False)["dressed"].agg(["sum", "size"])
    for key, row in dressed.iterrows():
        names = key if isinstance(key, tuple) else (key,)
        print("  " + ", ".join(f"{n} {v}" for n, v in zip(cells, names)) + f": dressed {row['sum']} of {row['size']}")
    if run.failed:
        print(
            f"dressing sweep: {run.failed} of {len(table)} trials raised an error (their rows' failure column; "
            f"the traceback in each one's summary in {args.out / 'trials'}): fix the cause, then rerun with "
            "--resume --retry-failed",
            file=sys.stderr,
        )
        return SWEEP_FAILED_TRIALS
    return 0


def _trial(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``dressing trial``: one trial, its figures on stdout, optionally a GIF and the JSON record."""
    from dressing.experiments.snapshots import FrameRecorder, write_gif
    from dressing.experiments.trial import run_trial

    perturbation = None if args.perturbation == "none" else args.perturbation
    if args.render is not None and args.render.suffix.lower() != ".gif":
        parser.error(f"{args.render}: --render writes a GIF; the name must end in .gif")
    for path in (args.render, args.json):
        if path is not None and not path.parent.is_dir():
            parser.error(f"{path}: the folder {path.parent} does not exist")
    recorder = FrameRecorder(every=0.1, width=400, height=300) if args.render is not None else None
    result = run_trial(args.scenario, args.method, perturbation, args.seed, on_tick=recorder)
    metrics = result.metrics()
    print(
        f"{result.scenario} / {result.method} / {perturbation or 'no push'} / seed {result.seed}: "
        f"{'dressed' if result.success else 'NOT dressed: ' + str(result.failure)} in {result.duration:.1f} s"
    )
    print(
        f"peak force {metrics['peak_force_n']:.1f} N; above 4 N: mean {metrics['mean_force_above_4n']:.1f} N "
        f"over {metrics['steps_above_4n']} steps; accumulated {metrics['accumulated_force_ns']:.1f} N·s; "
        f"estimate vs contact RMSE {result.force_tracking_rmse():.2f} N"
    )
    for event in result.events:
        if event["kind"] in SHOWN_EVENTS:
            detail = ", ".join(f"{k} {v}" for k, v in event["detail"].items() if k in ("phase", "name", "method"))
            print(f"  {event['time']:6.2f} s  {event['kind']}  {detail}")
    if args.json is not None:
        result.save(args.json)
        print(f"wrote {args.json}")
    if recorder is not None:
        print(f"wrote {write_gif(recorder.frames, args.render, speed=2.0)}: {len(recorder.frames)} frames at 2× speed")
    return 0 if result.success else 1


def _fit(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``dressing fit``: one posture file to one model file, or ``--all`` scenario models."""
    import dataclasses

    from dressing.experiments.modeling import MODEL_DIR, fit_scenario_models
    from dressing.postures import load_postures
    from dressing.user_model import UserModelConfig, fit_user_model

    options = {
        "seed": args.seed,
        "num_inducing": args.num_inducing,
        "max_iters": args.max_iters,
        "grid_side": args.grid_side,
    }
    try:
        config = dataclasses.replace(UserModelConfig(), **{k: v for k, v in options.items() if v is not None})
    except ValueError as err:
        parser.error(str(err))
    if args.all:
        if args.data is not None:
            parser.error("give either a posture file or --all, not both")
        for path in fit_scenario_models(args.out or MODEL_DIR, config=config, progress=True):
            print(f"wrote {path}")
        return 0
    if args.data is None or args.out is None:
        parser.error("give a posture file and -o MODEL (or use --all)")
    if args.out.suffix != ".npz":
        parser.error(f"{args.out}: model files are .npz archives; the name must end in .npz")
    if not args.out.parent.is_dir():
        parser.error(f"{args.out}: the folder {args.out.parent} does not exist")
    try:
        recording = load_postures(args.data)
        model = fit_user_model(recording.postures, config)
    except FileNotFoundError:
        parser.error(f"{args.data}: no such file")
    except ValueError as err:
        parser.error(str(err))
    model.save(args.out)
    print(
        f"wrote {args.out}: user model of {len(recording)} postures of {recording.metadata['scenario']}, "
        f"seed {config.seed}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())

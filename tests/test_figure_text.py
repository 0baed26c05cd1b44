"""Every figure the package draws, on real data: no text collides, leaves the figure or reads mirrored (issue 37).

Each public figure function of :mod:`dressing.plots`, and Fig 7's, is called as the notebooks and
``dressing reproduce`` call it, on the same small real runs: the V-C trials, the quick V-B fit,
the committed V-D trials, the push checks, the held arm, a sweep of two damper gains. Each figure is drawn
on an Agg canvas (what saving it as a PNG does) and measured with that canvas's renderer:
:func:`text_collisions` (a text off the figure, on another text, on a legend or a colour bar),
:func:`hidden_data` (data under a legend), :func:`misread_3d_labels` (a 3-D axis label upside
down or top to bottom).
"""

from __future__ import annotations

import inspect
import json
import tempfile
from functools import cache
from itertools import combinations
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.axis import Axis
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PathCollection
from matplotlib.legend import Legend
from matplotlib.text import Text
from mpl_toolkits.mplot3d import Axes3D
from scipy.spatial import cKDTree

from dressing import plots
from dressing.assistant import AssistantConfig
from dressing.control import (
    ControllerConfig,
    HierarchicalController,
    damper_speed,
    force_task_jacobian,
    null_space_projector,
    waypoint_twist,
)
from dressing.damped_least_squares import damped_least_squares
from dressing.experiments.held_arm import USER_DIRECTIONS, hand_stiffness_check, sudden_move_against_gripper
from dressing.experiments.hierarchical_control import (
    PERTURBATION,
    SCENARIO,
    force_peaks,
    run_control_experiment,
    summarise,
)
from dressing.experiments.modeling import HEALTHY, LIMITED, model_path, run_modeling
from dressing.experiments.push_check import PUSH_CHECK_DAMPING, push_during_path
from dressing.experiments.segments import FORCE_THRESHOLD
from dressing.experiments.snapshots import fig7_frames, figure_7_strip
from dressing.experiments.sweep import run_sweep
from dressing.experiments.trial import run_trial
from dressing.force import deadband
from dressing.methods import ALL_METHODS
from dressing.model import ArmModel
from dressing.postures import DATA_DIR, load_postures
from dressing.sim.baxter import Baxter, BaxterConfig
from dressing.sim.human import (
    ARM_JOINT_NAMES,
    CONDITIONS,
    DRESSING_SCENARIOS,
    IMPEDANCE_LEVELS,
    USERS,
    SimulatedUser,
    arm_postures,
    body_clearance,
    get_scenario,
    make_scenario,
)
from dressing.sim.human.recording import dataset_for
from dressing.sim.reach import check_dressing_path
from dressing.sim.scene import Scene
from dressing.trajectory import TrajectoryConfig, TrajectoryUpdater
from dressing.user_model import LatentUserModel

ROOT = Path(__file__).resolve().parents[1]

OVERLAP_PX = 1.0
"""Two outlines collide when each reaches more than this far into the other, pixels at the figure's dpi:
neighbouring labels may touch."""


# ---------------------------------------------------------------- the measure


def drawn(fig):
    """Draw ``fig`` on an Agg canvas (what saving it as a PNG does) and return the canvas's renderer."""
    FigureCanvasAgg(fig).draw()
    return fig.canvas.get_renderer()


def drawn_ticks(axis: Axis) -> list:
    """The ticks ``axis`` draws: those inside its view interval (it keeps others, unseen)."""
    transform = axis.get_transform()
    low, high = sorted(transform.transform(np.asarray(axis.get_view_interval(), float)))
    margin = 1e-9 * max(high - low, 1.0)
    return [
        tick
        for tick in (*axis.get_major_ticks(), *axis.get_minor_ticks())
        if tick.get_visible() and low - margin <= transform.transform(tick.get_loc()) <= high + margin
    ]


def shown_texts(artist, legend=None, axes=None):
    """Every visible, non-empty text under ``artist``, each with the legend and the axes it belongs to (or None)."""
    if not artist.get_visible():
        return
    if isinstance(artist, Legend):
        legend = artist
    if getattr(artist, "axes", None) is artist:
        axes = artist
    if isinstance(artist, Text):
        if artist.get_text().strip():
            yield artist, legend, axes
        return
    children = artist.get_children()
    if isinstance(artist, Axis):
        children = [artist.label, artist.offsetText]
        children += [label for tick in drawn_ticks(artist) for label in (tick.label1, tick.label2)]
    elif axes is artist and not artist.axison:  # ax.axis("off"): drawn without its axes
        children = [child for child in children if not isinstance(child, Axis)]
    for child in children:
        yield from shown_texts(child, legend, axes)


def corners(box) -> np.ndarray:
    """A :class:`~matplotlib.transforms.Bbox` as its four corners, shape (4, 2), display pixels."""
    return np.array([[box.x0, box.y0], [box.x1, box.y0], [box.x1, box.y1], [box.x0, box.y1]])


def outline(text: Text, renderer) -> np.ndarray:
    """The rectangle a text fills, turned with it, as four corners, shape (4, 2), display pixels.

    A turned text's window extent is the upright box around its rectangle, much
    larger than the text; the rectangle has the size the text has upright and
    the extent's centre.
    """
    box = text.get_window_extent(renderer)
    if text.get_rotation() % 180.0 == 0.0:
        return corners(box)
    upright = Text(text=text.get_text(), fontproperties=text.get_fontproperties(), linespacing=text.get_linespacing())
    upright.set_figure(text.get_figure(root=True))
    width, height = upright.get_window_extent(renderer).size
    angle = np.deg2rad(text.get_rotation())
    turn = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    half = 0.5 * np.array([[-width, -height], [width, -height], [width, height], [-width, height]])
    return np.asarray(box.get_points().mean(axis=0)) + half @ turn.T


def depth(a: np.ndarray, b: np.ndarray) -> float:
    """How far two convex outlines reach into each other, pixels: their least overlap along any edge's normal."""
    least = np.inf
    for shape in (a, b):
        for edge in np.roll(shape, -1, axis=0) - shape:
            if np.hypot(*edge) > 0.0:
                normal = np.array([-edge[1], edge[0]]) / np.hypot(*edge)
                along_a, along_b = a @ normal, b @ normal
                least = min(least, min(along_a.max(), along_b.max()) - max(along_a.min(), along_b.min()))
    return least


def collide(a: np.ndarray, b: np.ndarray) -> bool:
    return depth(a, b) > OVERLAP_PX


def within(shape: np.ndarray, box) -> bool:
    """Whether an outline lies inside a box, give or take :data:`OVERLAP_PX`."""
    low, high = shape.min(axis=0), shape.max(axis=0)
    return bool(np.all(low >= box.p0 - OVERLAP_PX) and np.all(high <= box.p1 + OVERLAP_PX))


def describe(text: Text) -> str:
    """A text as a failure message names it: its kind, its words, its axes' title."""
    where = f" in {text.axes.get_title()!r}" if text.axes is not None and text.axes.get_title() else ""
    return f"{type(text).__name__.lower()} {text.get_text()!r}{where}"


def text_collisions(fig) -> list[str]:
    """Every collision of the figure's texts, a sentence each; none for a clean figure.

    The figure is drawn first; every extent is its renderer's. A text is any
    visible, non-empty :class:`~matplotlib.text.Text` the figure draws: titles,
    axis labels, the drawn tick labels, offset texts, texts, annotations, contour
    labels, legend entries and titles, colour bar labels. Each is its
    :func:`outline` (turned with the text). A text collides when it

    - leaves the figure;
    - overlaps another text (so an annotation, a contour label);
    - overlaps a legend it is not part of;
    - overlaps a colour bar (its axes) it is not part of;
    - placed in a 2-D axes (a text, an annotation, a contour label), crosses that axes' frame.

    Outlines may touch: each overlap must reach more than :data:`OVERLAP_PX` into both.
    """
    renderer = drawn(fig)
    texts = [(text, legend, axes, outline(text, renderer)) for text, legend, axes in shown_texts(fig)]
    legends = {legend: corners(legend.get_window_extent(renderer)) for _, legend, _, _ in texts if legend is not None}
    bars = {ax: corners(ax.get_window_extent(renderer)) for ax in fig.axes if ax.get_label() == "<colorbar>"}
    found = []
    for text, legend, axes, shape in texts:
        if not within(shape, fig.bbox):
            found.append(f"{describe(text)} leaves the figure")
        for other, box in legends.items():
            if other is not legend and collide(shape, box):
                found.append(f"{describe(text)} overlaps {legend_name(other)}")
        for bar, box in bars.items():
            if bar is not axes and bar.get_visible() and collide(shape, box):
                found.append(f"{describe(text)} overlaps the colour bar {bar.get_ylabel() or bar.get_xlabel()!r}")
        if axes is not None and not isinstance(axes, Axes3D) and text in axes.texts:
            if not within(shape, axes.get_window_extent(renderer)):
                found.append(f"{describe(text)} crosses its axes' frame")
    for (a, _, _, shape_a), (b, _, _, shape_b) in combinations(texts, 2):
        if collide(shape_a, shape_b):
            found.append(f"{describe(a)} overlaps {describe(b)}")
    return found


NO_MARKER = ("None", "none", "", " ", None)
"""What :meth:`~matplotlib.lines.Line2D.get_marker` gives for a line drawn without markers."""


def legend_name(legend) -> str:
    """A legend as a failure message names it: by its first entry."""
    return f"the legend of {legend.texts[0].get_text()!r}, ..." if legend.texts else "an empty legend"


def line_name(line) -> str:
    """A line as a failure message names it: by its label, or by its marker if it has none."""
    if not line.get_label().startswith("_"):
        return f"line {line.get_label()!r}"
    return f"the {line.get_marker()!r} marks" if line.get_marker() not in NO_MARKER else "an unlabelled line"


def hidden_data(fig) -> list[str]:
    """Every line, mark or point of a 2-D axes that a legend covers, a sentence each; none for a clean figure.

    The data are the vertices of the axes' lines of three points or more, every
    marker, and every scatter point; reference lines (a two-point line without
    markers: ``axhline``, ``axvline``) may pass under a legend.
    """
    renderer = drawn(fig)
    legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend() is not None)]
    found = []
    for ax in fig.axes:
        if isinstance(ax, Axes3D) or not ax.get_visible():
            continue
        where = f"in {ax.get_title()!r}" if ax.get_title() else f"of {ax.get_ylabel()!r}"
        marks = [
            (line_name(line), line.get_transform().transform(line.get_xydata()))
            for line in ax.get_lines()
            if line.get_visible() and (len(line.get_xydata()) > 2 or line.get_marker() not in NO_MARKER)
        ]
        marks += [
            ("a scatter", points.get_offset_transform().transform(points.get_offsets()))
            for points in ax.collections
            if isinstance(points, PathCollection) and points.get_visible() and len(points.get_offsets())
        ]
        for legend in legends:
            box = legend.get_window_extent(renderer)
            for name, points in marks:
                under = int(np.sum(np.all((points > box.p0) & (points < box.p1), axis=1)))
                if under:
                    found.append(f"{legend_name(legend)} covers {under} of the {len(points)} points of {name} {where}")
    return found


def misread_3d_labels(fig) -> list[str]:
    """Every 3-D axis label that reads upside down or top to bottom, a sentence each.

    A label reads the right way round when its baseline runs to the right,
    rising or falling by at most 45°, or straight up (90°, as a 2-D y label
    reads): its rotation, once the figure is drawn, in [-45°, 90°]. Matplotlib
    turns a long 3-D label along its axis's projection, to between -90° and
    90°: a z axis leaning a little to the left gives -88°, the label read top
    to bottom.
    """
    drawn(fig)
    found = []
    for ax in fig.axes:
        if isinstance(ax, Axes3D) and ax.get_visible():
            for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
                rotation = (axis.label.get_rotation() + 180.0) % 360.0 - 180.0
                if axis.label.get_text() and not -45.0 <= rotation <= 90.0 + 1e-6:
                    found.append(f"{axis.label.get_text()!r} in {ax.get_title()!r} reads at {rotation:.0f}°")
    return found


# ---------------------------------------------------------------- the real data, as the notebooks compute it


@cache
def vc_trials() -> dict:
    """V-C: the three methods on the shoulder-limited user, pushed (notebooks 07 and 09, Fig 5)."""
    return run_control_experiment(seed=0)


@cache
def modeling():
    """V-B, the quick run (notebooks 05 and 08 as the docs build runs them)."""
    return run_modeling(quick=True, seed=0)


@cache
def shoulder_model():
    """The V-C user's fitted model (notebooks 06 and 11)."""
    return LatentUserModel.load(model_path(SCENARIO))


@cache
def vd_summaries() -> list[dict]:
    """The committed V-D trials (``figures/trials``), as notebook 10 reads them."""
    return [json.loads(path.read_text()) for path in sorted((ROOT / "figures" / "trials").glob("*.json"))]


@cache
def push_traces() -> dict:
    """Notebook 03's push checks: the full controller and position control only, then a 15 N and a long push."""
    return {
        "full controller (eq 1)": push_during_path(high_priority=True, seed=4),
        "position control only": push_during_path(high_priority=False, seed=4),
        "strong": push_during_path(high_priority=True, seed=4, force=15.0),
        "long": push_during_path(high_priority=True, seed=4, force=15.0, push_duration=3.0, duration=5.0),
    }


@cache
def eq1_state() -> dict:
    """Notebook 03's eq 1 at one posture: a 10 N push, the waypoint 30 cm to the left."""
    config = ControllerConfig()
    with Scene() as scene:
        baxter = Baxter(scene)
        scene.step(20)
        position, orientation, J = ArmModel("right").kinematics(baxter.joint_positions("right"))
        limits = baxter.velocity_limits("right")
    Jv = J[:3]
    target = position + np.array([0.0, 0.3, 0.0])
    h = deadband(10.0 * np.array([1.0, -0.5, -0.5]) / np.linalg.norm([1.0, -0.5, -0.5]), 4.0)
    Jc = force_task_jacobian(h, Jv)
    t_dot = damper_speed(h, config.damping)
    twist = waypoint_twist(position, orientation, target, orientation, config.td, config.waypoint_speed)
    qdot0, _ = damped_least_squares(J, twist, config.dls_epsilon, config.dls_lambda_max)
    qdot_hp = np.linalg.pinv(Jc[None, :])[:, 0] * t_dot
    qdot = HierarchicalController(config, velocity_limits=limits).step(h, J, position, orientation, target, orientation)
    cartesian = {
        "Jv q̇0 (waypoint task alone)": Jv @ qdot0,
        "Jv (I - Jc+Jc) q̇0 (projected)": Jv @ null_space_projector(Jc) @ qdot0,
        "Jv Jc+ ṫ (damper)": Jv @ qdot_hp,
        "Jv q̇ (eq 1, total)": Jv @ qdot,
    }
    return {"config": config, "J": J, "n_hat": h / np.linalg.norm(h), "cartesian": cartesian, "t_dot": t_dot}


# ---------------------------------------------------------------- each figure, as the notebooks and reproduce call it


def velocity_command():
    request = np.array([0.3, -0.3, 0.2, 0.5, 0.0, -0.4, 0.0])
    log = {"time": [], "commanded": [], "velocity": [], "gripper": []}
    with Scene() as scene:
        baxter = Baxter(scene, BaxterConfig(torque_noise_std=0.0))
        baxter.command_velocities("right", 6 * request)
        while scene.time < 0.8 + 2.5:
            if scene.time < 0.8:
                baxter.command_velocities("right", request)
                last_command = scene.time
            scene.step()
            log["time"].append(scene.time)
            log["commanded"].append(np.zeros(7) if baxter.holding("right") else request)
            log["velocity"].append(baxter.joint_state("right").velocity)
            log["gripper"].append(baxter.gripper_pose("right")[0])
        timeout = baxter.config.command_timeout
    log = {key: np.array(value) for key, value in log.items()}
    return plots.velocity_command_figure(
        log["time"], log["commanded"], log["velocity"], log["gripper"], last_command, timeout
    )


def eq1_geometry():
    state = eq1_state()
    return plots.eq1_geometry_figure(state["n_hat"], state["cartesian"], state["t_dot"])


def controller_rules():
    state = eq1_state()
    return plots.controller_rules_figure(state["config"], state["J"], state["n_hat"], other_damping=PUSH_CHECK_DAMPING)


def push_displacement():
    traces = push_traces()
    return plots.push_displacement_figure({label: traces[label] for label in list(traces)[:2]})


def push_force():
    traces = push_traces()
    return plots.push_force_figure({label: traces[label] for label in list(traces)[:2]})


def yielding():
    traces = push_traces()
    return plots.yielding_figure({10.0: traces["full controller (eq 1)"], 15.0: traces["strong"]}, PUSH_CHECK_DAMPING)


def long_push():
    check = ControllerConfig(damping=PUSH_CHECK_DAMPING)
    trace = push_traces()["long"]
    sigma = trace.smallest_singular_values(ArmModel("right"))
    return plots.long_push_figure(trace, check.damping, check.waypoint_speed, sigma, check.dls_epsilon, path_length=0.3)


def hand_reach():
    rng = np.random.default_rng(0)
    hands = {}
    for name, ranges in CONDITIONS.items():
        q = rng.uniform(ranges.low, ranges.high, (3000, 4))
        q = q[body_clearance(q, USERS["user1"]) >= 0.01]
        scenario = make_scenario("user1", name)
        hands[name] = scenario.placement.to_user(arm_postures(q, USERS["user1"], scenario.placement)[:, :3])
    return plots.hand_reach_figure(hands)


def recording():
    data = load_postures(DATA_DIR / "user1-shoulder.npz")
    scenario = get_scenario("user1-shoulder")
    truth = arm_postures(data.joint_angles, scenario.body, scenario.placement)
    window = data.time < 20.0
    return plots.recording_figure(
        data.time[window], data.joint_angles[window], data.postures[window], truth[window], "user1, shoulder brace"
    )


def dressing_path():
    with Scene() as world:
        robot = Baxter(world, visual_shapes=False)
        human = SimulatedUser(world, get_scenario("user1-shoulder"), visual_shapes=False)
        path = check_dressing_path(robot, human)
    return plots.dressing_path_figure(path.points, path.joint_positions, 0.02, "user1-shoulder")


def hand_stiffness():
    pushes = hand_stiffness_check("user1-healthy", newtons=3.0, seconds=2.0)
    return plots.hand_stiffness_figure(pushes, list(IMPEDANCE_LEVELS), USER_DIRECTIONS)


def sudden_move():
    return plots.sudden_move_figure(sudden_move_against_gripper("user1-shoulder"))


def fig3():
    return plots.figure_3_latent_space(modeling().latent)


def fig4():
    result = modeling()
    return plots.figure_4_densities(result.model.grid_latent_, result.densities)


def facets():
    result = modeling()
    return plots.figure_3_facets(result.latent, result.model.grid_latent_, result.support_mass, result.inside_healthy)


def grid_postures():
    result = modeling()
    model = result.model
    peaks = {name: model.grid_latent_[np.argmax(density)] for name, density in result.densities.items()}
    recorded = np.vstack([load_postures(DATA_DIR / dataset_for(n).filename).postures for n in (HEALTHY, *LIMITED)])
    return plots.grid_postures_figure(model, np.vstack(list(result.latent.values())), peaks, recorded)


def latent_walk():
    result = modeling()
    H = result.latent[HEALTHY]
    walk_x = np.linspace(np.quantile(H[:, 0], 0.02), np.quantile(H[:, 0], 0.98), 6)
    walk = np.column_stack([walk_x, np.full_like(walk_x, np.median(H[:, 1]))])
    return plots.latent_walk_figure(result.model, result.densities[HEALTHY], walk, "healthy density and the walk")


def joint_coverage():
    angles = {name: load_postures(DATA_DIR / dataset_for(name).filename).joint_angles for name in (HEALTHY, *LIMITED)}
    q = angles[HEALTHY]
    first_half = cKDTree(q[: len(q) // 2])
    distances = {HEALTHY: first_half.query(q[len(q) // 2 :])[0]}
    distances.update({name: first_half.query(angles[name])[0] for name in LIMITED})
    ranges = {name: CONDITIONS[name.split("-", 1)[1]] for name in LIMITED}
    return plots.joint_coverage_figure(angles, get_scenario(HEALTHY).ranges, ranges, distances, ARM_JOINT_NAMES)


def trajectory_update() -> dict:
    """Notebook 06's updater (eq 8 with dr the arm's radius) and its three cases."""
    scenario = get_scenario(SCENARIO)
    config = TrajectoryConfig(
        arm_radius=scenario.body.arm_radius, distance_bound=0.15, distance_bound_step=0.05, distance_bound_max=0.30
    )
    updater = TrajectoryUpdater.from_user_model(shoulder_model(), config)
    rest = arm_postures(scenario.rest_posture, scenario.body, scenario.placement)
    data = load_postures(DATA_DIR / dataset_for(SCENARIO).filename)
    moved = data.postures[np.random.default_rng(3).integers(len(data))]

    def on_arm(posture, segment, fraction):
        hand, elbow, shoulder = posture.reshape(3, 3)
        start, end = (hand, elbow) if segment == "forearm" else (elbow, shoulder)
        return start + fraction * (end - start)

    cases = {
        "a": (rest, on_arm(rest, "forearm", 0.5) + [0.0, 0.0, 0.06], "forearm"),
        "b": (moved, on_arm(moved, "forearm", 0.2) + [0.06, 0.0, 0.0], "forearm"),
        "c": (rest, on_arm(rest, "upper_arm", 0.5) + [0.0, 0.0, 0.06], "upper_arm"),
    }
    offsets = np.linspace(0.0, 0.7, 141)
    above = [on_arm(rest, "forearm", 0.5) + [0.0, 0.0, h] for h in offsets]
    return {
        "updater": updater,
        "config": config,
        "cases": cases,
        "standoff": AssistantConfig().shoulder_standoff,
        "offsets": offsets,
        "sweep": [updater.select(point, "forearm") for point in above],
        "nearest": np.array([updater.distances(point).min() for point in above]),
        "recorded_length": plots.arm_lengths(data.postures)[0],
    }


def eq8_selection():
    state = trajectory_update()
    updater, cases = state["updater"], state["cases"]
    choices = {name: updater.select(gripper, phase) for name, (_, gripper, phase) in cases.items()}
    return plots.eq8_selection_figure(shoulder_model(), updater, cases, choices, state["standoff"])


def select_sweep():
    state = trajectory_update()
    lengths = state["recorded_length"]
    return plots.select_sweep_figure(
        state["offsets"], state["sweep"], state["nearest"], state["config"].arm_radius, (lengths.min(), lengths.max())
    )


def fig5():
    results = vc_trials()
    rows = summarise(results)
    return plots.figure_5_control(
        results,
        peaks={m: row["peak_times_s"] for m, row in rows.items()},
        labels={m: row["peak_context"] for m, row in rows.items()},
    )


def force_traces():
    results = vc_trials()
    return plots.force_traces_figure(results, {m: force_peaks(r) for m, r in results.items()}, FORCE_THRESHOLD)


def segment_steps():
    return plots.segment_steps_figure({method: result.metrics() for method, result in vc_trials().items()})


def sleeve_paths():
    return plots.sleeve_paths_figure(vc_trials())


def fig6():
    return plots.figure_6_generalizability(vd_summaries(), DRESSING_SCENARIOS, ALL_METHODS)


def fig6_segments():
    return plots.figure_6_segments(vd_summaries(), ALL_METHODS)


def boxes_with_points():
    return plots.boxes_with_points_figure(vd_summaries(), DRESSING_SCENARIOS, ALL_METHODS)


@cache
def tracking_trials() -> dict:
    """Notebook 11: the tracker and the proposed method on the V-C user and push, and the spans of the trial."""
    model = shoulder_model()
    results = {m: run_trial(SCENARIO, m, PERTURBATION, seed=0, model=model) for m in ("tracking", "proposed")}
    events = results["tracking"].events
    move = next(e for e in events if e["kind"] == "perturbation")
    return {
        "results": results,
        "move": (move["time"], move["time"] + move["detail"]["duration_s"]),
        "pushes": list(
            zip(
                [e["time"] for e in events if e["kind"] == "push_start"],
                [e["time"] for e in events if e["kind"] == "push_end"],
            )
        ),
        "retargets": [e["time"] for e in events if e["kind"] == "retarget"],
        "upper_arm": next(e["time"] for e in events if e["kind"] == "phase" and e["detail"]["phase"] == "upper_arm"),
    }


def particle_snapshots():
    state = tracking_trials()
    tracking = state["results"]["tracking"]
    move, pushes, retargets, upper_arm = (state[key] for key in ("move", "pushes", "retargets", "upper_arm"))
    snap_times = np.array([p["time"] for p in tracking.particles])
    first_retarget = retargets[0] if retargets else move[1]
    wanted = {
        "start": snap_times[0],
        "the move begins": move[0],
        "during the push": 0.5 * (pushes[0][0] + first_retarget) if pushes else move[1],
        "after the re-target": first_retarget,
        "forearm, later": 0.5 * (first_retarget + upper_arm),
        "upper arm": 0.5 * (upper_arm + snap_times[-1]),
    }
    chosen = {}
    for name, t in wanted.items():
        later = np.flatnonzero(snap_times >= t - 1e-6)
        chosen[name] = int(later[0]) if later.size else len(snap_times) - 1
    spans = {"move": move, "pushes": pushes, "retargets": retargets, "upper_arm": upper_arm}
    model = shoulder_model()
    return plots.particle_snapshots_figure(tracking, model, model.project(tracking.true_posture), chosen, spans)


def belief_error():
    state = tracking_trials()
    return plots.belief_error_figure(state["results"], state["move"], state["upper_arm"])


def grid_metric():
    """Notebook 12's sweep of the damper gain, one trial a cell."""
    with tempfile.TemporaryDirectory(prefix="figure-text-") as folder:
        spec = Path(folder) / "damping.toml"
        spec.write_text(
            'scenarios = ["user1-shoulder"]\nmethods = ["proposed", "no_online_update"]\ntrials = 1\n\n'
            "[grid]\nassistant.controller.damping = [0.05, 0.1]\n"
        )
        run_sweep(spec, Path(folder) / "out", progress=False)
        table = pd.read_parquet(Path(folder) / "out" / "table.parquet")
    return plots.grid_metric_figure(
        table, "assistant.controller.damping", "peak_force_n", "damper gain D, (m/s)/N", "peak force, N"
    )


def fig7():
    result, frames = fig7_frames("user1-elbow", "proposed", PERTURBATION, 0, width=360, height=270)
    return figure_7_strip(frames, title=f"user1-elbow, proposed: {'dressed' if result.success else result.failure}")


def claims_robustness():
    """The robustness study's committed summary (``figures/robustness.json``, notebook 13)."""
    return plots.claims_robustness_figure(json.loads((ROOT / "figures" / "robustness.json").read_text()))


def jitter_errors():
    """Eq 7 and min_risk at one recorded V-D re-target, P_g moved by 1 and 3 cm in 40 random directions."""
    from dressing.experiments.modeling import scenario_model
    from dressing.experiments.trial import TrialConfig
    from dressing.methods import get_method
    from dressing.phases import Phase
    from dressing.robust_retarget import TARGET_JOINT

    sets = json.loads((ROOT / "benchmarks" / "data" / "retarget_states.json").read_text())["sets"]
    trial = next(t for t in sets["vd"] if t["scenario"] == "user4-elbow+shoulder")
    state = trial["states"][0]
    model, config = scenario_model(trial["scenario"]), TrialConfig().trajectory
    phase, true = Phase(state["phase"]), np.array(state["true_posture"])
    directions = np.random.default_rng(0).standard_normal((40, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    errors = {}
    for name in ("proposed", "min_risk"):
        policy = get_method(name).build(model, config)
        errors[name] = {
            radius: np.array(
                [
                    np.linalg.norm(
                        policy.retarget(np.array(state["p_g"]) + radius * u, phase).posture.ravel()[TARGET_JOINT[phase]]
                        - true[TARGET_JOINT[phase]]
                    )
                    for u in directions
                ]
            )
            for radius in (0.01, 0.03)
        }
    return plots.jitter_errors_figure(errors)


FIGURES = {
    "velocity_command_figure": velocity_command,
    "eq1_geometry_figure": eq1_geometry,
    "controller_rules_figure": controller_rules,
    "push_displacement_figure": push_displacement,
    "push_force_figure": push_force,
    "yielding_figure": yielding,
    "long_push_figure": long_push,
    "hand_reach_figure": hand_reach,
    "recording_figure": recording,
    "dressing_path_figure": dressing_path,
    "hand_stiffness_figure": hand_stiffness,
    "sudden_move_figure": sudden_move,
    "figure_3_latent_space": fig3,
    "figure_4_densities": fig4,
    "figure_3_facets": facets,
    "grid_postures_figure": grid_postures,
    "latent_walk_figure": latent_walk,
    "joint_coverage_figure": joint_coverage,
    "eq8_selection_figure": eq8_selection,
    "select_sweep_figure": select_sweep,
    "figure_5_control": fig5,
    "force_traces_figure": force_traces,
    "segment_steps_figure": segment_steps,
    "sleeve_paths_figure": sleeve_paths,
    "figure_6_generalizability": fig6,
    "figure_6_segments": fig6_segments,
    "boxes_with_points_figure": boxes_with_points,
    "particle_snapshots_figure": particle_snapshots,
    "belief_error_figure": belief_error,
    "grid_metric_figure": grid_metric,
    "figure_7_strip": fig7,
    "claims_robustness_figure": claims_robustness,
    "jitter_errors_figure": jitter_errors,
}
"""Each public figure function of :mod:`dressing.plots`, and Fig 7's
(:func:`dressing.experiments.snapshots.figure_7_strip`) → how to draw it on real data."""


# ---------------------------------------------------------------- the tests


def test_every_public_figure_function_is_drawn_here():
    functions = {
        name
        for name, function in inspect.getmembers(plots, inspect.isfunction)
        if inspect.signature(function).return_annotation in ("Figure", "ShownFigure")
    }
    assert functions <= set(FIGURES)


@pytest.mark.parametrize("name", FIGURES)
def test_no_text_collides_no_legend_hides_data_and_every_3d_label_reads_right(name):
    fig = FIGURES[name]()
    problems = text_collisions(fig) + hidden_data(fig) + misread_3d_labels(fig)
    assert not problems, f"{name}:\n" + "\n".join(problems)


def figure_5_as_on_main(results, peaks, labels):
    """Fig 5 as main drew it before issue 37 (commit 192158d): each peak's text beside its mark, the legend in
    the top panel's upper right."""
    fig, (top, bottom) = plots.subplots(2, 1, figsize=(7.0, 5.2), sharex=True)
    for method, result in reversed(list(results.items())):
        colour, label = plots.METHOD_COLOURS[method], plots.METHOD_LABELS[method]
        top.plot(result.time, result.force_magnitude(), color=colour, lw=1.0, label=label)
        bottom.plot(result.time, result.accumulated_force(), color=colour, lw=1.5, label=label)
        times = np.asarray(peaks[method])
        values = np.interp(times, result.time, result.force_magnitude())
        top.plot(times, values, "v", color=colour, ms=6)
        for t, value, text in zip(times, values, labels[method]):
            top.annotate(text, (t, value), xytext=(4, 4), textcoords="offset points", fontsize=6.5, color=colour)
    top.axhline(4.0, color="k", ls="--", lw=0.8)
    top.set_ylabel("external force |h_ext| (N)")
    top.legend(fontsize=8, loc="upper right")
    bottom.set_ylabel("accumulated force (N·s)")
    bottom.set_xlabel("time from the start of dressing (s)")
    return fig


def test_the_finder_reports_fig_5_as_main_drew_it():
    rows = summarise(vc_trials())
    fig = figure_5_as_on_main(
        vc_trials(),
        {m: row["peak_times_s"] for m, row in rows.items()},
        {m: row["peak_context"] for m, row in rows.items()},
    )
    found = text_collisions(fig)
    assert "annotation 'upper_arm, initial waypoint' overlaps the legend of 'without online update', ..." in found
    assert "annotation 'upper_arm, initial waypoint' crosses its axes' frame" in found
    shared = "annotation 'forearm, initial waypoint, during the move'"
    assert f"{shared} overlaps {shared}" in found
    assert any(
        line.startswith("the legend of 'without online update', ... covers 1 of the 1 points of the 'v' marks")
        for line in hidden_data(fig)
    )


def test_the_finder_tells_turned_texts_apart_and_sees_the_figure_s_edge_and_colour_bars():
    fig, (left, right) = plots.subplots(1, 2, figsize=(6.0, 3.0), layout=None)
    turned = [  # two parallel texts at 60°: their upright boxes overlap, the texts do not
        left.text(x, 0.5, "a turned label", rotation=60.0, ha="center", va="center", fontsize=8) for x in (0.3, 0.42)
    ]
    renderer = drawn(fig)
    assert collide(*(corners(text.get_window_extent(renderer)) for text in turned))
    assert text_collisions(fig) == []
    left.text(0.32, 0.5, "a third", rotation=60.0, ha="center", va="center", fontsize=8)
    fig.text(1.0, 0.5, "past the edge")
    fig.colorbar(right.pcolormesh(np.arange(9.0).reshape(3, 3)), ax=right, label="bar")
    fig.text(0.8, 0.5, "on the bar", fontsize=12)
    fig.add_axes((0.9, 0.1, 0.3, 0.3)).axis("off")  # its tick labels would leave the figure, but are not drawn
    found = text_collisions(fig)
    assert "text 'a turned label' overlaps text 'a third'" in found
    assert "text 'past the edge' leaves the figure" in found
    assert "text 'on the bar' overlaps the colour bar 'bar'" in found
    assert [line for line in found if "leaves the figure" in line] == ["text 'past the edge' leaves the figure"]


def test_a_3d_z_label_leaning_left_reads_top_to_bottom_unless_label_axes_3d_sets_it_upright():
    fig = plots.ShownFigure(figsize=(5.0, 4.0), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    ax.set(xlabel="vx (m/s)", ylabel="vy (m/s)", zlabel="vz (m/s)")
    ax.view_init(elev=20, azim=-120)
    assert misread_3d_labels(fig) == ["'vz (m/s)' in '' reads at -88°"]
    plots.label_axes_3d(ax, ("vx (m/s)", "vy (m/s)", "vz (m/s)"))
    assert misread_3d_labels(fig) == []

"""Figures of the user model and the trajectory update (notebooks 05, 06 and 08).

Latent maps with the support of a set of latent points (its 99 % highest-density
region, the rule of :func:`dressing.latent_density.fraction_inside`), Fig 3 drawn
in facets over the healthy support, the reconstructed postures of the latent
grid, eq 8's feasible set, and the healthy recording's coverage of the joint
ranges. Each function returns a :class:`~dressing.plots.base.ShownFigure`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib import colormaps, patheffects
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from dressing.arm_posture import PHASE_JOINT, ArmPosture
from dressing.latent_density import latent_density
from dressing.plots.base import (
    BASE_AXES_LABELS,
    SUBSET_COLOURS,
    SUBSET_LABELS,
    ShownFigure,
    condition_of,
    grid_image,
    label_axes_3d,
    plot_arm,
    plot_latent_density,
    set_equal_aspect_3d,
    subplots,
)

_DEG = np.pi / 180.0

_OUTLINED = [patheffects.Stroke(linewidth=2.4, foreground="k"), patheffects.Normal()]
"""A white line's black rim, so that it shows on a white legend as on a dark map."""


def support_region(grid_latent: np.ndarray, points: np.ndarray, mass: float = 0.99) -> tuple[np.ndarray, float]:
    """The KDE of ``points`` (eq 6) on a latent grid and the level that bounds their ``mass`` highest-density region.

    The region is the rule of :func:`dressing.latent_density.fraction_inside`:
    where the density is at least its ``1 - mass`` quantile over the points
    themselves.

    Returns
    -------
    density : ndarray, shape (M,)
        On the grid, normalised with the points' own values.
    level : float
        The region's boundary on the same scale.
    """
    points = np.asarray(points, float)
    values = latent_density(points, np.vstack([grid_latent, points]))
    return values[: len(grid_latent)], float(np.quantile(values[len(grid_latent) :], 1.0 - mass))


def draw_support(
    ax, grid_latent: np.ndarray, support: tuple[np.ndarray, float], colour: str, fill: bool = True, alpha: float = 0.18
):
    """Draw a highest-density region (``support``: :func:`support_region`'s density and level) into ``ax``:
    filled lightly, and outlined."""
    density, level = support
    first, second, image = grid_image(grid_latent, density)
    if fill:
        ax.contourf(first, second, image, levels=[level, np.inf], colors=[colour], alpha=alpha)
    ax.contour(first, second, image, levels=[level], colors=[colour], linewidths=1.2)


def figure_3_facets(
    latent: Mapping[str, np.ndarray], grid_latent: np.ndarray, mass: float = 0.99, inside: Mapping | None = None
) -> ShownFigure:
    """Fig 3 in facets: each limited subset drawn over the healthy points and the healthy support.

    The paper's Fig 3 (:func:`~dressing.plots.paper.figure_3_latent_space`)
    draws every subset in one panel, healthy first, so the later subsets
    cover the healthy points and by eye may seem to lie outside them. Here
    each limited subset has its own panel, on top of the healthy points
    (light) and the healthy support (shaded, outlined): a point is "inside"
    when it lies in the shaded region.

    Parameters
    ----------
    latent : mapping of str to ndarray, shape (N_s, 2)
        Latent points by subset; the first is the healthy one.
    grid_latent : ndarray, shape (M, 2)
        The latent grid the support is drawn on.
    mass : float
        The support's probability mass.
    inside : mapping of str to float, optional
        Each limited subset's share inside the healthy support, for the titles.
    """
    names = list(latent)
    healthy, limited = names[0], names[1:]
    fig, axes = subplots(1, len(limited), figsize=(5.2 * len(limited), 4.8), sharex=True, sharey=True, squeeze=False)
    H = np.asarray(latent[healthy], float)
    support = support_region(grid_latent, H, mass)
    green = SUBSET_COLOURS["healthy"]
    for ax, name in zip(axes[0], limited):
        draw_support(ax, grid_latent, support, green, alpha=0.15)
        ax.scatter(*H.T, s=1, color=green, alpha=0.25, linewidths=0, rasterized=True)
        points = np.asarray(latent[name], float)
        colour = SUBSET_COLOURS[condition_of(name)]
        ax.scatter(*points.T, s=1.5, color=colour, alpha=0.5, linewidths=0, rasterized=True)
        title = SUBSET_LABELS[condition_of(name)]
        if inside is not None and name in inside:
            title += f": {inside[name]:.0%} inside"
        ax.set(title=title, xlabel="latent dimension 1")
    axes[0, 0].set_ylabel("latent dimension 2")
    handles = [
        Patch(facecolor=green, alpha=0.3, edgecolor=green, label=f"healthy support ({mass:.0%} highest density)"),
        Line2D([], [], ls="", marker="o", ms=5, color=green, alpha=0.5, label=SUBSET_LABELS["healthy"]),
    ] + [
        Line2D(
            [], [], ls="", marker="o", ms=5, color=SUBSET_COLOURS[condition_of(n)], label=SUBSET_LABELS[condition_of(n)]
        )
        for n in limited
    ]
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=8, frameon=False)
    return fig


def arm_lengths(postures: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each posture's arm length, hand → elbow → shoulder, and hand height above the shoulder, m, shape (N,) each."""
    p = np.asarray(postures, float).reshape(-1, 3, 3)
    length = np.linalg.norm(p[:, 0] - p[:, 1], axis=1) + np.linalg.norm(p[:, 1] - p[:, 2], axis=1)
    return length, p[:, 0, 2] - p[:, 2, 2]


def grid_postures_figure(
    model, points: np.ndarray, peaks: Mapping[str, np.ndarray], recorded: np.ndarray
) -> ShownFigure:
    """What the latent grid holds: the density, the hand's height and the arm's length of each grid posture, and arms.

    Parameters
    ----------
    model : LatentUserModel
        A fitted model; its grid (``grid_latent_``, ``grid_density_``,
        ``grid_postures_``) is drawn.
    points : ndarray, shape (N, 2)
        The latent points of the data; their support is outlined on each map.
    peaks : mapping of str to ndarray, shape (2,)
        Subset name → its density peak on the grid (a star, and its
        reconstructed arm in 3-D).
    recorded : ndarray, shape (P, 9)
        Recorded postures: the arm-length colour scale is centred on their
        range, so that a grid arm longer or shorter than any recorded one
        stands out.
    """
    grid = model.grid_latent_
    length, height = arm_lengths(model.grid_postures_)
    rec_length, _ = arm_lengths(recorded)
    fig = ShownFigure(figsize=(14, 10), layout="constrained")
    maps = [fig.add_subplot(2, 2, k) for k in (1, 2, 3)]
    mesh = plot_latent_density(maps[0], grid, model.grid_density_)
    fig.colorbar(mesh, ax=maps[0], label="normalised density")
    maps[0].set_title("density; the peaks (stars)")
    first, second, image = grid_image(grid, 100 * height)
    pm = maps[1].pcolormesh(first, second, image, cmap="coolwarm", shading="nearest", rasterized=True)
    fig.colorbar(pm, ax=maps[1], label="hand above shoulder (cm)")
    maps[1].set_title("the reconstructed arm: hand height")
    first, second, image = grid_image(grid, 100 * length)
    low, high = 100 * rec_length.min(), 100 * rec_length.max()
    span = max(high - low, 1.0)
    pm = maps[2].pcolormesh(
        first, second, image, cmap="PuOr_r", vmin=low - span, vmax=high + span, shading="nearest", rasterized=True
    )
    bar = fig.colorbar(pm, ax=maps[2], label="arm length, hand → elbow → shoulder (cm)", extend="both")
    bar.ax.axhspan(low, high, color="k", alpha=0.25)
    maps[2].set_title(f"the reconstructed arm: length (recorded {low:.0f}-{high:.0f} cm, shaded on the bar)")
    support = support_region(grid, points)
    for ax in maps:
        draw_support(ax, grid, support, "k", fill=False)
        for name, x in peaks.items():
            ax.plot(*x, "*", ms=14, mec="k", color=SUBSET_COLOURS[condition_of(name)])
        ax.set(xlabel="latent dimension 1", ylabel="latent dimension 2")
    ax3 = fig.add_subplot(2, 2, 4, projection="3d")
    arms, variance = model.reconstruct(np.array(list(peaks.values())))
    for name, posture, var in zip(peaks, arms, variance):
        label = f"{SUBSET_LABELS[condition_of(name)]} peak (GP std {1000 * np.sqrt(var):.0f} mm)"
        plot_arm(ax3, posture, SUBSET_COLOURS[condition_of(name)], label=label)
    label_axes_3d(ax3, BASE_AXES_LABELS)
    ax3.set_title("reconstructed arms at the peaks (big dot: hand)")
    set_equal_aspect_3d(ax3)
    ax3.view_init(elev=20, azim=-120)
    ax3.legend(fontsize=8, loc="upper left")
    fig.legend(
        handles=[Line2D([], [], color="k", lw=1.2, label="support of the data (99 % highest density)")],
        loc="outside lower center",
        fontsize=9,
        frameon=False,
    )
    return fig


def latent_walk_figure(model, density: np.ndarray, walk: np.ndarray, title: str = "the walk") -> ShownFigure:
    """A walk through the latent space: the points on a density map, and the arm the model reads at each.

    Parameters
    ----------
    model : LatentUserModel
    density : ndarray, shape (M,)
        The density drawn under the walk, on ``model.grid_latent_``.
    walk : ndarray, shape (K, 2)
        Latent points, in walking order.
    """
    postures, variance = model.reconstruct(walk)
    colours = colormaps["viridis"](np.linspace(0, 1, len(walk)))
    fig = ShownFigure(figsize=(13, 5.5), layout="constrained")
    ax = fig.add_subplot(1, 2, 1)
    mesh = plot_latent_density(ax, model.grid_latent_, density)
    fig.colorbar(mesh, ax=ax, label="normalised density")
    ax.scatter(*walk.T, c=colours, s=80, edgecolors="w", zorder=3)
    ax.set_title(title)
    ax3 = fig.add_subplot(1, 2, 2, projection="3d")
    for x, posture, var, colour in zip(walk, postures, variance, colours):
        plot_arm(ax3, posture, colour, label=f"x = ({x[0]:.2f}, {x[1]:.2f}), GP std {1000 * np.sqrt(var):.0f} mm")
    label_axes_3d(ax3, BASE_AXES_LABELS)
    ax3.set_title("the arm along the walk (big dot: hand)")
    set_equal_aspect_3d(ax3)
    ax3.view_init(elev=20, azim=-120)
    ax3.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return fig


def eq8_selection_figure(
    model,
    updater,
    cases: Mapping[str, tuple],
    choices: Mapping[str, object],
    shoulder_standoff: float,
) -> ShownFigure:
    """Eq 8's feasible grid points on the latent map and the chosen posture in 3-D, one row per gripper position.

    Parameters
    ----------
    model : LatentUserModel
        The model the updater was built from (its grid and density).
    updater : TrajectoryUpdater
        The updater that chose: its feasible set is drawn (:meth:`TrajectoryUpdater.feasible_set`).
    cases : mapping of str to (arm, gripper, phase)
        Case name → the current arm (9,), the gripper position (3,) and the phase.
    choices : mapping of str to TargetChoice
        Case name → ``updater.select(gripper, phase)``.
    shoulder_standoff : float
        How far short of ŷ*'s shoulder the upper-arm phase drives, m
        (:attr:`dressing.assistant.AssistantConfig.shoulder_standoff`): the
        target drawn is the one the robot drives to
        (:meth:`dressing.arm_posture.ArmPosture.target_for`).
    """
    grid, density = model.grid_latent_, model.grid_density_
    fig = ShownFigure(figsize=(13, 5.2 * len(cases)), layout="constrained")
    for row, (name, (arm, gripper, phase)) in enumerate(cases.items()):
        choice = choices[name]
        eq8 = updater.feasible_set(gripper)
        feasible, d = eq8.mask, np.sqrt(eq8.distance2)
        ax = fig.add_subplot(len(cases), 2, 2 * row + 1)
        plot_latent_density(ax, grid, density)
        first, second, image = grid_image(grid, feasible.astype(float))
        ax.contourf(first, second, image, levels=[0.5, 1.5], colors="white", alpha=0.45)
        first, second, distance = grid_image(grid, d)
        bounds = {"dr": (updater.config.arm_radius, "k", []), "dl": (eq8.bound, "w", _OUTLINED)}
        for value, colour, outline in bounds.values():
            contour = ax.contour(first, second, distance, levels=[value], colors=[colour], linewidths=1.2)
            contour.set_path_effects(outline)
        key = [
            Line2D([], [], color=colour, lw=1.2, path_effects=outline, label=f"d = {name} = {100 * value:.1f} cm")
            for name, (value, colour, outline) in bounds.items()
        ]
        key.append(Patch(facecolor="white", edgecolor="0.6", label="eq 8 holds"))
        if not choice.hold:
            key += ax.plot(*grid[choice.index], "*", ms=20, color="magenta", mec="k", label="chosen grid point")
        ax.legend(
            handles=key, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=len(key), fontsize=8, frameon=False
        )
        chosen = "no choice" if choice.hold else f"chosen f̂ = {choice.density:.2f}"
        ax.set_title(f"({name}) {phase} phase: {feasible.sum()} grid points satisfy eq 8, {chosen}")
        ax3 = fig.add_subplot(len(cases), 2, 2 * row + 2, projection="3d")
        plot_arm(ax3, arm, "0.6", label="current arm (unseen by the robot)")
        ax3.plot(*gripper, "kX", ms=12, label="gripper Pg")
        if not choice.hold:
            plot_arm(ax3, choice.posture, "magenta", label=f"chosen ŷ*, d = {choice.distance * 100:.1f} cm")
            target = ArmPosture(choice.posture).target_for(phase, shoulder_standoff)
            ax3.plot(*target, "*", ms=20, color="gold", mec="k", label=f"new target: ŷ*'s {PHASE_JOINT[phase]}")
            ax3.plot(*np.column_stack([gripper, target]), "k--", lw=1)
        label_axes_3d(ax3, BASE_AXES_LABELS)
        ax3.set_title(f"({name}) status {choice.status.value}")
        set_equal_aspect_3d(ax3)
        ax3.view_init(elev=25, azim=30)
        ax3.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0.9, 0.9))
    return fig


def select_sweep_figure(
    offsets: np.ndarray,
    choices: Sequence,
    nearest: np.ndarray,
    arm_radius: float,
    recorded_lengths: tuple[float, float] | None = None,
) -> ShownFigure:
    """The updater's answer as the gripper moves away from the arm: its status, the distances, the chosen arm.

    Parameters
    ----------
    offsets : ndarray, shape (K,)
        How far the gripper is from where it started, m.
    choices : sequence of TargetChoice
        ``updater.select`` at each offset.
    nearest : ndarray, shape (K,)
        The distance to the nearest grid arm at each offset, m.
    arm_radius : float
        dr, m.
    recorded_lengths : (float, float), optional
        The shortest and longest arm (hand → elbow → shoulder) of the user's
        recording, m: a third panel draws the chosen arm's length against them.
    """
    statuses = list(dict.fromkeys(str(c.status) for c in choices))
    codes = {status: k for k, status in enumerate(statuses)}
    panels = 2 if recorded_lengths is None else 3
    fig, axes = subplots(1, panels, figsize=(6.5 * panels, 3.8))
    axes[0].plot(100 * offsets, [codes[str(c.status)] for c in choices], "o-", ms=3)
    axes[0].set(
        yticks=list(codes.values()),
        yticklabels=statuses,
        xlabel="gripper above the forearm (cm)",
        title="status of select()",
    )
    axes[1].plot(100 * offsets, 100 * np.asarray(nearest), label="nearest grid arm")
    axes[1].plot(100 * offsets, [np.nan if c.hold else 100 * c.distance for c in choices], label="chosen arm's d")
    axes[1].plot(100 * offsets, [100 * c.distance_bound for c in choices], "k--", label="dl used")
    axes[1].axhline(100 * arm_radius, color="grey", lw=0.8, label="dr")
    axes[1].set(xlabel="gripper above the forearm (cm)", ylabel="cm", title="distances")
    axes[1].legend(fontsize=8)
    if recorded_lengths is not None:
        lengths = [np.nan if c.hold else 100 * arm_lengths(c.posture)[0][0] for c in choices]
        axes[2].axhspan(
            100 * recorded_lengths[0],
            100 * recorded_lengths[1],
            color="tab:green",
            alpha=0.2,
            label="the recorded arms",
        )
        axes[2].plot(100 * offsets, lengths, "o-", ms=3, color="magenta", label="chosen ŷ*")
        axes[2].set(
            xlabel="gripper above the forearm (cm)",
            ylabel="arm length, hand → elbow → shoulder (cm)",
            title="the chosen posture's arm",
        )
        axes[2].legend(fontsize=8)
    return fig


def joint_coverage_figure(
    angles: Mapping[str, np.ndarray],
    healthy_range,
    ranges: Mapping[str, object],
    distances: Mapping[str, np.ndarray],
    joint_names: Sequence[str],
) -> ShownFigure:
    """How the healthy recording covers the joint ranges, and how far each recording lies from it.

    Parameters
    ----------
    angles : mapping of str to ndarray, shape (N, 4)
        Scenario name → its recording's joint angles, rad; the first is the healthy one.
    healthy_range : JointRanges
        The healthy ranges (the histograms' extent).
    ranges : mapping of str to JointRanges
        Scenario name → its ranges, drawn as bars above the histograms.
    distances : mapping of str to ndarray
        Scenario name → each posture's distance to the nearest posture of the
        healthy recording's first half, rad.
    joint_names : sequence of str
    """
    names = list(angles)
    healthy, limited = names[0], names[1:]
    q = angles[healthy]
    fig = ShownFigure(figsize=(14, 7.2), layout="constrained")
    grid = fig.add_gridspec(2, 4, height_ratios=[1, 1.1])
    shares = [
        np.histogram(q[:, j], np.linspace(healthy_range.low[j], healthy_range.high[j], 11))[0] / len(q)
        for j in range(4)
    ]
    top = 100 * max(share.max() for share in shares)
    for j, joint in enumerate(joint_names):
        ax = fig.add_subplot(grid[0, j])
        low, high = healthy_range.low[j] / _DEG, healthy_range.high[j] / _DEG
        ax.hist(
            q[:, j] / _DEG,
            bins=np.linspace(low, high, 11),
            weights=np.full(len(q), 100 / len(q)),
            color=SUBSET_COLOURS["healthy"],
            alpha=0.8,
            edgecolor="w",
        )
        for k, name in enumerate(limited):
            r = ranges[name]
            ax.plot(
                [r.low[j] / _DEG, r.high[j] / _DEG],
                [top * (1.08 + 0.08 * k)] * 2,
                lw=4,
                color=SUBSET_COLOURS[condition_of(name)],
                solid_capstyle="butt",
                label=f"{condition_of(name)} range",
            )
        ax.set(xlim=(low, high), ylim=(0, 1.35 * top), xlabel=f"{joint.replace('_', ' ')} (°)")
        if j == 0:
            ax.set_ylabel("healthy postures per tenth of the range (%)")
            fig.legend(*ax.get_legend_handles_labels(), loc="outside upper right", ncol=3, fontsize=8, frameon=False)
    ax = fig.add_subplot(grid[1, :2])
    for name, d in distances.items():
        label = "healthy, 2nd half" if name == healthy else f"{condition_of(name)}-braced"
        ax.plot(
            np.sort(d),
            np.linspace(0, 1, len(d)),
            color=SUBSET_COLOURS[condition_of(name)],
            lw=1.8,
            label=f"{label} (median {np.median(d):.2f} rad)",
        )
    ax.set(
        xlabel="distance to the nearest posture of the healthy 1st half (rad)",
        ylabel="share of postures",
        xlim=(0, None),
        ylim=(0, 1),
        title="how far each recording lies from the healthy one",
    )
    ax.legend(fontsize=8, loc="lower right")
    ax = fig.add_subplot(grid[1, 2:])
    for name in limited:
        ax.plot(*angles[name][:, [1, 3]].T / _DEG, ".", ms=1, alpha=0.15, color=SUBSET_COLOURS[condition_of(name)])
    ax.plot(*q[:, [1, 3]].T / _DEG, ".", ms=1.5, alpha=0.5, color=SUBSET_COLOURS["healthy"])
    ax.set(
        xlabel="shoulder elevation (°)",
        ylabel="elbow flexion (°)",
        xlim=(healthy_range.low[1] / _DEG, healthy_range.high[1] / _DEG),
        ylim=(healthy_range.low[3] / _DEG, healthy_range.high[3] / _DEG),
        title="elbow against elevation: healthy (green) over the braced",
    )
    fig.suptitle("the healthy recording in joint space", x=0.02, ha="left")
    return fig

"""Benchmark of the user model (Section IV-B, V-B): fit time, KDE grid time, reconstruction error.

Usage::

    python benchmarks/user_model.py [DATA_GLOB]

``DATA_GLOB`` (optional) names recorded posture files, e.g. ``'data/*.npz'``:
each an ``.npz`` file holding an array ``postures`` of shape (N, 9) (hand,
elbow, shoulder xyz in the robot base frame, m), one file per recorded
condition. All files together are the "all" dataset (35,403 postures in the
paper); the first file in sorted order is the "user" dataset, of which 2,000
random postures are held out and the rest fitted.

Without ``DATA_GLOB`` the postures are synthetic, standing in for the
simulated user's recordings until those exist: a right arm with a fixed
shoulder (upper arm 0.30 m, forearm 0.27 m), its four joints (shoulder flexion,
abduction, rotation, elbow flexion) drawn uniformly in their ranges, and 3 mm of
Gaussian noise on every coordinate; four conditions of the paper's sizes
(healthy 9,565, elbow-limited 9,001, shoulder-limited 8,434, both 8,403) whose
braces narrow the elbow and the shoulder ranges. The user dataset is the
healthy one, with 2,000 more healthy postures drawn as the held-out set.

Measured: the fit of the "all" and of the "user" dataset with the default
:class:`dressing.user_model.UserModelConfig`, the KDE of eq 6 of all latent
points on the 10,000-point grid, and the held-out reconstruction RMSE over all
nine coordinates (project into the latent space, reconstruct) of the user's
GP-LVM against 2-D PCA fitted to the same postures. Figures are printed; the
last stdout line is one JSON object with keys ``fit_all_s``, ``fit_user_s``,
``kde_grid_s``, ``rmse_gplvm_mm``, ``rmse_pca_mm`` (and the dataset sizes and,
for several files, the containment fractions of Fig 3).
"""

from __future__ import annotations

import glob
import json
import sys
import time
from pathlib import Path

import numpy as np

from dressing.user_model import LatentUserModel, UserModelConfig, fraction_inside, latent_density

HELD_OUT = 2000

# Joint ranges (rad) of the synthetic arm: flexion, abduction, rotation, elbow.
HEALTHY = ((-0.3, 1.6), (0.0, 1.4), (-0.6, 0.8), (0.0, 2.2))
ELBOW_BRACE = (0.3, 0.9)
SHOULDER_BRACE = ((0.0, 0.7), (0.2, 0.7), (-0.3, 0.3))
SIZES = {"healthy": 9565, "elbow": 9001, "shoulder": 8434, "elbow_shoulder": 8403}


def _rotation(axis: int, angle: np.ndarray) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    R = np.zeros(angle.shape + (3, 3))
    R[..., axis, axis] = 1.0
    R[..., i, i] = c
    R[..., j, j] = c
    R[..., i, j] = -s
    R[..., j, i] = s
    return R


def synthetic_postures(n: int, ranges, rng: np.random.Generator, noise: float = 0.003) -> np.ndarray:
    """Postures (n, 9), m, of a 4-joint right arm with joint angles uniform in ``ranges``."""
    flexion, abduction, rotation, elbow = (rng.uniform(lo, hi, n) for lo, hi in ranges)
    shoulder = np.array([0.75, -0.45, 0.25])
    R = _rotation(1, flexion) @ _rotation(0, abduction) @ _rotation(2, rotation)
    down = np.array([0.0, 0.0, -1.0])
    elbow_pos = shoulder + 0.30 * (R @ down)
    hand = elbow_pos + 0.27 * ((R @ _rotation(1, elbow)) @ down)
    Y = np.hstack([hand, elbow_pos, np.broadcast_to(shoulder, hand.shape)])
    return Y + noise * rng.standard_normal(Y.shape)


def synthetic_conditions(rng: np.random.Generator) -> dict[str, np.ndarray]:
    """The four synthetic conditions of Section V-B, healthy first."""
    shoulder_limited = SHOULDER_BRACE + (HEALTHY[3],)
    ranges = {
        "healthy": HEALTHY,
        "elbow": HEALTHY[:3] + (ELBOW_BRACE,),
        "shoulder": shoulder_limited,
        "elbow_shoulder": SHOULDER_BRACE + (ELBOW_BRACE,),
    }
    return {name: synthetic_postures(SIZES[name], ranges[name], rng) for name in SIZES}


def pca_rmse(train: np.ndarray, test: np.ndarray) -> float:
    """RMSE (m) of 2-D PCA fitted on ``train`` reconstructing ``test``."""
    mean = train.mean(axis=0)
    _, _, Vt = np.linalg.svd(train - mean, full_matrices=False)
    reconstructed = (test - mean) @ Vt[:2].T @ Vt[:2] + mean
    return float(np.sqrt(np.mean((reconstructed - test) ** 2)))


def main(argv: list[str]) -> None:
    rng = np.random.default_rng(20170924)
    if len(argv) > 1:
        files = sorted(glob.glob(argv[1]))
        if not files:
            raise SystemExit(f"no files match {argv[1]!r}")
        conditions = {Path(f).stem: np.load(f, allow_pickle=False)["postures"] for f in files}
        first = conditions[Path(files[0]).stem]
        order = rng.permutation(first.shape[0])
        user, held_out = first[order[HELD_OUT:]], first[order[:HELD_OUT]]
        source = f"{len(files)} file(s) matching {argv[1]}"
    else:
        conditions = synthetic_conditions(rng)
        user = conditions["healthy"]
        held_out = synthetic_postures(HELD_OUT, HEALTHY, rng)
        source = "synthetic 4-joint arm"
    all_postures = np.vstack(list(conditions.values()))
    config = UserModelConfig()
    print(f"data: {source}; all {all_postures.shape[0]} postures, user {user.shape[0]}, held out {held_out.shape[0]}")
    print(f"config: {config}")

    start = time.perf_counter()
    model_all = LatentUserModel(config).fit(all_postures)
    fit_all_s = time.perf_counter() - start
    print(f"fit, all postures:  {fit_all_s:7.2f} s")

    start = time.perf_counter()
    model_user = LatentUserModel(config).fit(user)
    fit_user_s = time.perf_counter() - start
    print(f"fit, user postures: {fit_user_s:7.2f} s")

    start = time.perf_counter()
    latent_density(model_all.latent_, model_all.grid_latent_, config.bandwidth)
    kde_grid_s = time.perf_counter() - start
    print(f"KDE of {all_postures.shape[0]} latent points on {config.grid_side**2} grid points: {kde_grid_s:.2f} s")

    start = time.perf_counter()
    reconstructed, _ = model_user.reconstruct(model_user.project(held_out))
    project_s = time.perf_counter() - start
    rmse_gplvm = float(np.sqrt(np.mean((reconstructed - held_out) ** 2)))
    rmse_pca = pca_rmse(user, held_out)
    print(f"project + reconstruct {held_out.shape[0]} held-out postures: {project_s:.2f} s")
    print(
        f"held-out RMSE: GP-LVM {1000 * rmse_gplvm:.1f} mm, 2-D PCA {1000 * rmse_pca:.1f} mm, "
        f"ratio {rmse_gplvm / rmse_pca:.2f}"
    )
    result = {
        "fit_all_s": round(fit_all_s, 2),
        "fit_user_s": round(fit_user_s, 2),
        "kde_grid_s": round(kde_grid_s, 3),
        "rmse_gplvm_mm": round(1000 * rmse_gplvm, 2),
        "rmse_pca_mm": round(1000 * rmse_pca, 2),
        "n_all": int(all_postures.shape[0]),
        "n_user": int(user.shape[0]),
    }

    names = list(conditions)
    if len(names) == 4:
        # Fig 3: each limited subset inside the first (healthy) one; the last
        # inside the overlap of the second and third.
        bounds = np.cumsum([0] + [c.shape[0] for c in conditions.values()])
        latent = {name: model_all.latent_[bounds[i] : bounds[i + 1]] for i, name in enumerate(names)}
        for name in names[1:]:
            fraction = fraction_inside(latent[name], [latent[names[0]]])
            result[f"inside_{names[0]}_{name}"] = round(fraction, 4)
            print(f"fraction of {name} inside the 99 % support of {names[0]}: {fraction:.3f}")
        fraction = fraction_inside(latent[names[3]], [latent[names[1]], latent[names[2]]])
        result[f"inside_{names[1]}_and_{names[2]}_{names[3]}"] = round(fraction, 4)
        print(f"fraction of {names[3]} inside the supports of both {names[1]} and {names[2]}: {fraction:.3f}")
    print(json.dumps(result))


if __name__ == "__main__":
    main(sys.argv)

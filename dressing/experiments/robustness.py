"""How robust are the paper's V-D claims: each claim tested world by world, over a sweep of sampled worlds.

A sweep with a ``[sample]`` (``sweeps/claims_robustness.toml``) runs the V-D
protocol in each of its worlds. :func:`claim_outcomes` tests every claim of
:data:`CLAIMS` within each world, with the rank-sum tests of ``dressing
reproduce`` (:func:`scipy.stats.ranksums`, two-sided, over all of a
method's trials in the world); :func:`summarise` gives each claim's fraction
of worlds, its 95 % interval over worlds (Clopper-Pearson), how it varies
with the sudden move (Kruskal-Wallis) and the sampled parameters' rank
correlation (Spearman) with the claim's statistic.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from dressing.experiments.sweep import grid_columns
from dressing.methods import METHODS

if TYPE_CHECKING:
    import pandas as pd

ALPHA = 0.05
"""The significance level of every claim's rank-sum test."""


@dataclass(frozen=True)
class Claim:
    """One V-D claim, as a rank-sum test within a world or as a share of dressed trials.

    Attributes
    ----------
    key : str
        Its short name (``R1``, ``R2``, ...).
    text : str
        What it says.
    metric : str or None
        The compared metric (``mean_force_above_4n`` or ``steps_above_4n``);
        None for a claim on dressed trials.
    method, other : str or tuple of str
        The compared methods (``method`` lower than ``other``); for a claim
        on dressed trials, ``method`` names the methods every trial of which
        must dress.
    significant : bool
        The paper's finding: a significant difference (``method`` lower), or
        none (p ≥ :data:`ALPHA`).
    """

    key: str
    text: str
    metric: str | None
    method: str | tuple[str, ...]
    other: str | None = None
    significant: bool = True


CLAIMS = (
    Claim("R1", "mean force above 4 N: proposed below position control", "mean_force_above_4n", *METHODS[:2]),
    Claim(
        "R2",
        "mean force above 4 N: proposed and no update not different",
        "mean_force_above_4n",
        "proposed",
        "no_online_update",
        significant=False,
    ),
    Claim("R3", "steps above 4 N: proposed below position control", "steps_above_4n", *METHODS[:2]),
    Claim("R3b", "steps above 4 N: proposed below no update", "steps_above_4n", "proposed", "no_online_update"),
    Claim("R5", "every trial of the paper's three methods dresses", None, METHODS),
    Claim("R5p", "every proposed trial dresses", None, ("proposed",)),
    Claim("T", "steps above 4 N: tracking below proposed (ours)", "steps_above_4n", "tracking", "proposed"),
    Claim("Tf", "mean force above 4 N: tracking below proposed (ours)", "mean_force_above_4n", "tracking", "proposed"),
    Claim("M", "steps above 4 N: min_risk below proposed (ours)", "steps_above_4n", "min_risk", "proposed"),
    Claim("Mf", "mean force above 4 N: min_risk below proposed (ours)", "mean_force_above_4n", "min_risk", "proposed"),
    Claim("Md", "min_risk dresses at least as many trials as proposed (ours)", None, ("min_risk",), "proposed"),
)
"""The claims of Section V-D (R1-R5, the paper's Table and text; R5p the proposed method's share), and ours
against the paper's method (T, Tf, M, Mf, Md)."""


def claim_outcome(world: pd.DataFrame, claim: Claim) -> dict:
    """One claim in one world's rows: ``holds``, ``statistic`` (the rank-sum z, or the share dressed) and ``p``.

    The rank-sum statistic is negative when ``claim.method``'s values are the
    lower. A claim on dressed trials holds when every trial of its methods
    dresses (or, with ``claim.other``, when ``method`` dresses at least as
    many as ``other``); its statistic is that share (or the difference of
    shares).
    """
    from scipy.stats import ranksums

    if claim.metric is None:
        share = float(world[world.method.isin(claim.method)].dressed.mean())
        if claim.other is None:
            return {"holds": bool(share == 1.0), "statistic": share, "p": np.nan}
        difference = share - float(world[world.method == claim.other].dressed.mean())
        return {"holds": bool(difference >= 0.0), "statistic": difference, "p": np.nan}
    values = [world[world.method == m][claim.metric].dropna().to_numpy(float) for m in (claim.method, claim.other)]
    test = ranksums(*values)
    z, p = float(test.statistic), float(test.pvalue)
    holds = (z < 0 and p < ALPHA) if claim.significant else p >= ALPHA
    return {"holds": bool(holds), "statistic": z, "p": p}


def world_parameters(table: pd.DataFrame) -> pd.DataFrame:
    """Each world's sampled values, one row per world, lists split into one column per element (``name[i]``).

    An element that is a constant multiple of an earlier one of its list (a
    scale drawn for every joint) is left out. Booleans become 0/1; the
    sudden move is the column ``perturbation``.
    """
    import pandas as pd

    columns = [name for name in grid_columns(table) if name != "world"]
    first = table.groupby("world", sort=True).first()
    out = {"perturbation": first.perturbation}
    for name in columns:
        values = first[name]
        if np.ndim(values.iloc[0]) == 0:
            out[name] = values.astype(float)
        else:
            kept = []
            for i in range(len(values.iloc[0])):
                element = values.map(lambda v, i=i: float(v[i]))
                if not any(_proportional(element, other) for other in kept):
                    out[f"{name}[{i}]"] = element
                    kept.append(element)
    return pd.DataFrame(out, index=first.index)


def _proportional(a: pd.Series, b: pd.Series) -> bool:
    """Whether two parameters' values are one a constant multiple of the other (the same parameter twice)."""
    return bool(np.all(b != 0) and np.allclose(a / b, (a / b).iloc[0]))


def claim_outcomes(table: pd.DataFrame, claims=CLAIMS) -> pd.DataFrame:
    """Every claim in every world of a sampled sweep's table: one row per world and claim.

    Columns ``world``, ``claim``, ``holds``, ``statistic``, ``p`` (:func:`claim_outcome`).
    """
    import pandas as pd

    rows = [
        {"world": int(world), "claim": claim.key, **claim_outcome(rows, claim)}
        for world, rows in table.groupby("world", sort=True)
        for claim in claims
    ]
    return pd.DataFrame(rows)


def summarise(table: pd.DataFrame, claims=CLAIMS) -> dict:
    """Each claim's fraction of worlds, its 95 % interval, and what decides it (``figures/robustness.json``).

    Returns
    -------
    dict
        ``worlds`` (their number), ``worlds_by_move``, ``trials``, ``rows_per_world``, and
        ``claims``: per claim key, ``text``, ``holds_in`` (worlds),
        ``fraction``, ``interval_95`` (Clopper-Pearson), ``by_move`` (the
        fraction per sudden move), ``move_p`` (Kruskal-Wallis over the
        sudden moves of the claim's statistic: whether the move decides
        it), and ``parameters``: per sampled
        parameter, Spearman's ρ with the claim's statistic and its p-value,
        most correlated first; ``decided_by`` lists those with p below 0.05
        over the number of parameters (Bonferroni);
        ``by_world``: each world's parameters and which claims hold in it.
    """
    from scipy.stats import binomtest, kruskal, spearmanr

    outcomes = claim_outcomes(table, claims)
    parameters = world_parameters(table)
    numeric = [c for c in parameters.columns if c != "perturbation" and parameters[c].nunique() > 1]
    result = {}
    for claim in claims:
        rows = outcomes[outcomes.claim == claim.key].set_index("world").loc[parameters.index]
        holds = int(rows.holds.sum())
        interval = binomtest(holds, len(rows)).proportion_ci(0.95, method="exact")
        correlations = {}
        for name in numeric:
            if rows.statistic.nunique() > 1:
                rho, p = spearmanr(parameters[name], rows.statistic)
                correlations[name] = {"rho": round(float(rho), 3), "p": float(p)}
        ranked = dict(sorted(correlations.items(), key=lambda item: -abs(item[1]["rho"])))
        groups = [rows.statistic[parameters.perturbation == move] for move in parameters.perturbation.unique()]
        move_p = float(kruskal(*groups).pvalue) if len(groups) > 1 and rows.statistic.nunique() > 1 else np.nan
        result[claim.key] = {
            "text": claim.text,
            "holds_in": holds,
            "fraction": holds / len(rows),
            "interval_95": [float(interval.low), float(interval.high)],
            "by_move": {
                move: float(rows.holds[parameters.perturbation == move].mean())
                for move in sorted(parameters.perturbation.unique())
            },
            "move_p": move_p,
            "parameters": ranked,
            "decided_by": [name for name, c in ranked.items() if c["p"] < ALPHA / max(len(numeric), 1)],
        }
    by_world = [
        {
            "world": int(world),
            **{name: v if isinstance(v, str) else float(v) for name, v in parameters.loc[world].items()},
            "holds": {row.claim: bool(row.holds) for row in outcomes[outcomes.world == world].itertuples()},
        }
        for world in parameters.index
    ]
    return {
        "worlds": len(parameters),
        "worlds_by_move": {move: int(n) for move, n in sorted(parameters.perturbation.value_counts().items())},
        "trials": len(table),
        "rows_per_world": int(table.groupby("world").size().iloc[0]),
        "claims": result,
        "by_world": by_world,
    }

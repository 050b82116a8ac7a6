"""Robustness of policies off design: one-axis sweeps and a pinned scenario set.

``python -m agents.robustness --policies none,llm,lrm,PATH.zip,... --out DIR [--points N]
[--scenarios SET] [--first K] [--n-beads B] [--jobs J] [--ray ADDRESS]``

Each entry of ``--policies`` is a specification as in :mod:`agents.evaluate` (``none``,
``llm``, ``lrm``, ``taper``, ``LAW:NAME`` for a saved design, or a trained model ``.zip``),
optionally labelled ``LABEL=SPEC`` (``residual=models/residual.zip``); the label defaults to the
specification. A SPEC that is a folder is a study of :mod:`agents.seeds`
(``rate=logs/seeds/rate``): each seed's kept model is a policy ``LABEL/seed_S`` of the
tables, and the sweeps' figures draw the seeds as one line, their median, in a band from
the best seed to the worst. A fixed law is flown as the env's passive law (the evaluation's
default: the law at the physics rate, exactly as :func:`tether_env.simulate` flies it, the
strongest way to fly it); a trained model is flown as a policy.

Every policy flies the same scenarios:

(a) each condition alone around the paper's design point (500 ft/s, mass ratio 0.01, drag
    ratio 2, EA 62,500 lbf), as in the paper's Figs. 11-22, past the training ranges:
    drop speed 300-1000 ft/s (linear), mass ratio 0.0025-0.08 (log-spaced), drag ratio 1-6
    (linear) and stiffness 0.25-4 times 62,500 lbf (log-spaced), ``--points`` values each;
(b) the scenarios of ``--scenarios`` (:mod:`agents.scenarios`: ``validation`` by default;
    ``test``, the sealed test set, only for the final figures), the first ``--first`` if given;
(c) the design point itself and its neighbourhood: each condition alone moved by
    :data:`NEIGHBOURHOOD_STEPS` (-10 % to +10 %), where a law designed at the point shows
    how sharp its optimum is.

Episodes run through :func:`agents.evaluate.evaluate` with pinned scenarios, as
(policy, chunk of scenarios) tasks of :func:`agents.pool.run_tasks`: a local pool of
``--jobs`` workers (in this process with ``--jobs 1``), or a Ray cluster with ``--ray
ADDRESS`` (``local`` starts one here); the results keep a fixed order whatever the
scheduling.

DIR receives:

- ``axes.csv``: one row per policy, axis and value;
- ``scenarios.csv``: one row per policy and scenario of the set;
- ``axis_<axis>.png`` (``<axis>``: ``drop_speed_fps``, ``mass_ratio``, ``drag_ratio``,
  ``stiffness_factor``): peak load, peak follower acceleration, time to steady state and J
  against the axis value, the training range shaded and the design point dashed;
- ``scenarios_J.png``: each policy's sorted J over the set (a performance profile), a study's
  seeds as their median in a band from the best to the worst;
- ``design_point.csv``: one row per policy and scenario of (c) (``condition`` and
  ``step`` empty at the design point itself);
- ``summary.md`` and ``summary.json``: per policy on the set, the mean, median,
  90th percentile and worst J; mean and 90th percentile of peak load, peak follower
  acceleration, time to steady state and miss distance; diverged episodes; and the win rate
  against each fixed-law policy (the fraction of scenarios with a lower J); and per policy
  its J at the design point and the mean, median and worst J over its neighbourhood.

An episode without metrics (diverged, or truncated before impact) counts as
J = :data:`tether_env.metrics.DIVERGED_J` (1e6) in the J statistics, win rates and ``objective_J``
columns, its other metric cells are empty, and it is counted; the other statistics are over
the finished episodes.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import FuncFormatter, NullFormatter
from matplotlib.transforms import blended_transform_factory

import tether_env  # noqa: F401  (registers the envs, in every worker too)
from tether_env.metrics import DIVERGED_J
from tether_env.params import Scenario, ScenarioRanges
from tether_env.provenance import command_line

from .evaluate import SUMMARY_KEYS, episode_J, evaluate, statistics
from .pool import run_tasks
from .scenarios import CONDITIONS, scenario_set
from .seeds import kept_models
from .slew import parse_slew, slew_prefix

METRICS = SUMMARY_KEYS
"""Metrics written for every episode (the simulator's keys), followed in the CSVs by ``diverged``."""
PROFILE_METRICS = ("max_tension_lbf", "max_follower_accel_g", "t_steady_s", "miss_distance_ft")
"""Metrics summarised by their mean and 90th percentile in the summary."""
DESIGN_POINT = Scenario()
"""The paper's design point: 500 ft/s, mass ratio 0.01, drag ratio 2, EA 62,500 lbf."""
NEIGHBOURHOOD_STEPS = (-0.10, -0.05, -0.02, 0.02, 0.05, 0.10)
"""Relative moves of one condition at a time around the design point, part (c)."""
CHUNK_SIZE = 20
"""Most scenarios in one worker task."""


@dataclass(frozen=True)
class Axis:
    """One condition swept alone around the design point."""

    name: str
    """Short name, used in ``axes.csv`` and the figure's file name."""
    label: str
    """Axis label of the figures."""
    low: float
    """First value of the sweep."""
    high: float
    """Last value of the sweep."""
    log: bool
    """Log-spaced values (and a log x axis)."""
    training: tuple[float, float]
    """The training range of the condition (:class:`~tether_env.params.ScenarioRanges`)."""
    design: float
    """The design point's value."""

    def values(self, points: int) -> list[float]:
        """``points`` values from :attr:`low` to :attr:`high`, linear or log-spaced."""
        grid = np.geomspace(self.low, self.high, points) if self.log else np.linspace(self.low, self.high, points)
        return [float(v) for v in grid]

    def scenario(self, value: float, base: Scenario = DESIGN_POINT) -> Scenario:
        """The design point with this axis's condition set to ``value``."""
        if self.name == "stiffness_factor":
            return base.replace(tether_stiffness_lbf=value * base.tether_stiffness_lbf)
        return base.replace(**{self.name: value})


_RANGES = ScenarioRanges()
AXES = (
    Axis("drop_speed_fps", "drop speed [ft/s]", 300.0, 1000.0, False, _RANGES.drop_speed_fps,
         DESIGN_POINT.drop_speed_fps),
    Axis("mass_ratio", "mass ratio [-]", 0.0025, 0.08, True, _RANGES.mass_ratio, DESIGN_POINT.mass_ratio),
    Axis("drag_ratio", "drag coefficient ratio [-]", 1.0, 6.0, False, _RANGES.drag_ratio, DESIGN_POINT.drag_ratio),
    Axis("stiffness_factor", "tether stiffness EA / 62,500 lbf [-]", 0.25, 4.0, True, _RANGES.stiffness_factor,
         1.0),
)
"""The four sweeps of part (a), as in the paper's Figs. 11-22 and past the training ranges."""


@dataclass(frozen=True)
class PolicyEntry:
    """A policy of the comparison."""

    label: str
    """Name in the tables and legends."""
    spec: str
    """Specification for :func:`agents.evaluate.evaluate`."""

    @property
    def passive(self) -> bool:
        """True for a fixed law, flown as the env's passive law (a trained model ``.zip`` is flown as a policy)."""
        return not self.spec.endswith(".zip")



def neighbourhood(base: Scenario = DESIGN_POINT) -> list[tuple[str, float, Scenario]]:
    """Part (c) without the point itself: ``(condition, relative step, scenario)``.

    Each condition of :data:`CONDITIONS` moved alone by each of :data:`NEIGHBOURHOOD_STEPS`.
    """
    return [(name, step, base.replace(**{name: getattr(base, name) * (1.0 + step)}))
            for name in CONDITIONS for step in NEIGHBOURHOOD_STEPS]


def summarize_design_point(policies: Sequence[PolicyEntry], at_point: Sequence[dict[str, Any]],
                           around: Sequence[Sequence[dict[str, Any]]]) -> dict[str, Any]:
    """Per policy: J at the design point, and the mean, median and worst J over its neighbourhood.

    Parameters
    ----------
    policies : sequence of PolicyEntry
        The policies.
    at_point : sequence of dict
        ``at_point[p]``: policy ``p``'s episode at the design point.
    around : sequence of sequence of dict
        ``around[p][k]``: policy ``p`` on the ``k``-th scenario of :func:`neighbourhood`.
    """
    out: dict[str, Any] = {}
    for policy, point, eps in zip(policies, at_point, around, strict=True):
        out[policy.label] = {"J": episode_J(point),
                             "neighbourhood": _stats([episode_J(e) for e in eps], ("mean", "median", "worst"))}
    return out


def design_point_markdown(summary: dict[str, Any]) -> str:
    """:func:`summarize_design_point`'s result as a Markdown table."""
    steps = ", ".join(f"{100 * s:+g} %" for s in NEIGHBOURHOOD_STEPS)
    lines = [f"Design point, and its neighbourhood: each condition alone moved by {steps} "
             f"({len(CONDITIONS) * len(NEIGHBOURHOOD_STEPS)} scenarios).", "",
             "| policy | J at the design point | neighbourhood mean J | median J | worst J |", "|---|---|---|---|---|"]
    for label, s in summary.items():
        n = s["neighbourhood"]
        lines.append(f"| `{label}` | {_fmt(s['J'])} | {_fmt(n['mean'])} | {_fmt(n['median'])} | {_fmt(n['worst'])} |")
    return "\n".join(lines) + "\n"


def parse_policies(text: str | Sequence[str]) -> list[PolicyEntry]:
    """Policies from a comma-separated list of ``SPEC`` or ``LABEL=SPEC`` entries.

    Parameters
    ----------
    text : str or sequence of str
        ``"none,llm:design_point,residual=models/residual.zip"`` or the entries as a list. A SPEC that
        is a folder is a study of :mod:`agents.seeds`: one entry ``LABEL/seed_S`` per seed
        (``slew:D:FOLDER``: each flown with that slew limit, :mod:`agents.slew`).

    Returns
    -------
    list of PolicyEntry
        In the given order; labels must be unique.
    """
    items = text.split(",") if isinstance(text, str) else list(text)
    out: list[PolicyEntry] = []
    for item in (i.strip() for i in items):
        if not item:
            continue
        label, spec = item.split("=", 1) if "=" in item else (item, item)
        label, spec = label.strip(), spec.strip()
        if not label or not spec:
            raise ValueError(f"policy entry must be SPEC or LABEL=SPEC, got {item!r}")
        slew = parse_slew(spec)
        prefix, path = ("", spec) if slew is None else (slew_prefix(slew[0]), slew[1])
        if Path(path).is_dir():  # a seeds study: each seed's kept model, drawn as one band
            out += [PolicyEntry(f"{label}/{seed}", f"{prefix}{model}") for seed, model in kept_models(Path(path))]
        else:
            out.append(PolicyEntry(label, spec))
    if not out:
        raise ValueError("no policies given")
    labels = [p.label for p in out]
    if len(set(labels)) != len(labels):
        raise ValueError(f"policy labels must be unique, got {labels}")
    return out


def run_chunk(spec: str, scenarios: Sequence[Scenario], n_beads: int,
              env_id: str | None = None) -> list[dict[str, Any]]:
    """Fly one policy over some scenarios (a worker task).

    Parameters
    ----------
    spec : str
        Policy specification (:mod:`agents.evaluate`).
    scenarios : sequence of Scenario
        The scenarios, one episode each.
    n_beads : int
        Tether beads of the env.
    env_id : str, optional
        Registered env id (a trained model's own by default).

    Returns
    -------
    list of dict
        :func:`agents.evaluate.run_episode`'s records, in the scenarios' order.
    """
    out = evaluate(spec, list(scenarios), env_id=env_id, env_kwargs={"n_beads": n_beads})
    episodes: list[dict[str, Any]] = out["episodes"]
    return episodes


def fly_all(
    policies: Sequence[PolicyEntry],
    scenarios: Sequence[Scenario],
    *,
    n_beads: int = 100,
    jobs: int = 2,
    env_id: str | None = None,
    chunk_size: int = CHUNK_SIZE,
    address: str | None = None,
) -> list[list[dict[str, Any]]]:
    """Every policy over the same scenarios, in a process pool or on a Ray cluster.

    Parameters
    ----------
    policies : sequence of PolicyEntry
        The policies.
    scenarios : sequence of Scenario
        The scenarios every policy flies.
    n_beads : int
        Tether beads of the env.
    jobs : int
        Local worker processes (:func:`agents.pool.run_tasks`); 1 runs here.
    env_id : str, optional
        Registered env id (a trained model's own by default).
    chunk_size : int
        Most scenarios in one task.
    address : str, optional
        A Ray cluster's address (``"local"``: start one here); None: the local pool.

    Returns
    -------
    list of list of dict
        ``out[p][i]``: policy ``p``'s episode on scenario ``i``.
    """
    cases = list(scenarios)
    chunk = max(1, min(chunk_size, math.ceil(len(cases) * len(policies) / max(1, 4 * jobs))))
    tasks = [(p, start) for p in range(len(policies)) for start in range(0, len(cases), chunk)]

    def args(task: tuple[int, int]) -> tuple[str, list[Scenario], int, str | None]:
        return policies[task[0]].spec, cases[task[1]:task[1] + chunk], n_beads, env_id

    results = run_tasks(run_chunk, [args(task) for task in tasks], jobs=jobs, address=address)
    out: list[list[dict[str, Any]]] = [[] for _ in policies]
    for (p, _), episodes in zip(tasks, results, strict=True):
        out[p].extend(episodes)
    return out


def episode_row(episode: dict[str, Any]) -> dict[str, Any]:
    """The metric cells of an episode (J = 1e6 and empty cells without metrics), and ``diverged``."""
    metrics = episode["metrics"]
    row: dict[str, Any] = {}
    for key in METRICS:
        if metrics is not None:
            row[key] = float(metrics[key])
        else:
            row[key] = DIVERGED_J if key == "objective_J" else None
    row["diverged"] = int(bool(episode["diverged"]) or metrics is None)
    return row


def write_csv(path: Path, rows: Sequence[dict[str, Any]], fields: Sequence[str]) -> None:
    """Rows as CSV, floats at full precision, ``None`` as an empty cell."""
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(fields))
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row.get(k) is None else repr(row[k]) if isinstance(row[k], float) else row[k])
                             for k in fields})


def _stats(values: Sequence[float], keys: Sequence[str]) -> dict[str, float | None]:
    """Some of :func:`agents.evaluate.statistics`, None for no value."""
    if len(values) == 0:
        return dict.fromkeys(keys)
    full = statistics(values)
    return {k: full[k] for k in keys}


BOOTSTRAP_RESAMPLES = 10_000
"""Resamples of the mean's bootstrap interval (:func:`mean_interval`)."""


def mean_interval(values: Sequence[float], confidence: float = 0.95) -> list[float]:
    """The mean's bootstrap confidence interval over scenarios (scipy's BCa, a fixed seed: reproducible)."""
    from scipy.stats import bootstrap

    arr = np.asarray(values, dtype=float)
    if np.all(arr == arr[0]):  # no spread: BCa is undefined, the interval is the value
        return [float(arr[0]), float(arr[0])]
    res = bootstrap((arr,), np.mean, confidence_level=confidence,
                    n_resamples=BOOTSTRAP_RESAMPLES, method="BCa", random_state=np.random.default_rng(0))
    return [float(res.confidence_interval.low), float(res.confidence_interval.high)]


def summarize_set(policies: Sequence[PolicyEntry], episodes: Sequence[Sequence[dict[str, Any]]]) -> dict[str, Any]:
    """Per policy statistics on the scenario set (see the module docstring).

    Parameters
    ----------
    policies : sequence of PolicyEntry
        The policies.
    episodes : sequence of sequence of dict
        ``episodes[p][i]``: policy ``p`` on scenario ``i`` of the set.

    Returns
    -------
    dict
        ``{label: {"spec", "mode", "episodes", "diverged", "J": {mean, mean_ci95, median, p90, worst},
        METRIC: {mean, p90}, "win_rate": {fixed-law label: fraction}}}``.
    """
    js = [np.array([episode_J(e) for e in eps]) for eps in episodes]
    fixed = [i for i, p in enumerate(policies) if p.passive]
    out: dict[str, Any] = {}
    for p, (policy, eps) in enumerate(zip(policies, episodes, strict=True)):
        finished = [e["metrics"] for e in eps if e["metrics"] is not None]
        entry: dict[str, Any] = {
            "spec": policy.spec,
            "mode": "passive law" if policy.passive else "policy",
            "episodes": len(eps),
            "diverged": sum(1 for e in eps if e["diverged"] or e["metrics"] is None),
            "J": _stats(js[p].tolist(), ("mean", "median", "p90", "worst")),
        }
        entry["J"]["mean_ci95"] = mean_interval(js[p].tolist()) if len(eps) > 1 else None
        for key in PROFILE_METRICS:
            entry[key] = _stats([float(m[key]) for m in finished], ("mean", "p90"))
        entry["win_rate"] = {
            policies[f].label: float(np.mean(js[p] < js[f])) if len(eps) else None for f in fixed if f != p
        }
        out[policy.label] = entry
    return out


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.4g}"


def summary_markdown(summary: dict[str, Any], n_scenarios: int) -> str:
    """The set's summary as a Markdown table.

    Parameters
    ----------
    summary : dict
        :func:`summarize_set`'s result.
    n_scenarios : int
        Size of the set flown.

    Returns
    -------
    str
        A heading line, the table, and a note on diverged episodes.
    """
    fixed = [label for label, s in summary.items() if s["mode"] == "passive law"]
    header = ["policy", "mode", "mean J", "95 % interval", "median J", "p90 J", "worst J",
              "load mean [lbf]", "load p90 [lbf]", "accel mean [g]", "accel p90 [g]",
              "t_ss mean [s]", "t_ss p90 [s]", "miss mean [ft]", "miss p90 [ft]", "diverged",
              *(f"win vs {f}" for f in fixed)]
    lines = [
        f"{n_scenarios} scenarios (lower J is better; a diverged episode counts as J = 1e6; the interval is "
        f"the mean's 95 % bootstrap interval over the scenarios).",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "|".join("---" for _ in header) + "|",
    ]
    for label, s in summary.items():
        ci = s["J"].get("mean_ci95")
        cells = [f"`{label}`", s["mode"], _fmt(s["J"]["mean"]), f"{_fmt(ci[0])}-{_fmt(ci[1])}" if ci else "-",
                 *(_fmt(s["J"][k]) for k in ("median", "p90", "worst"))]
        for key in PROFILE_METRICS:
            cells += [_fmt(s[key]["mean"]), _fmt(s[key]["p90"])]
        cells.append(str(s["diverged"]))
        cells += ["-" if f == label else _fmt(s["win_rate"].get(f)) for f in fixed]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _save(fig: Figure, path: Path) -> None:
    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=110)


def line_style(index: int) -> dict[str, Any]:
    """Colour, line style and marker of the ``index``-th policy: distinct for up to 30 policies."""
    group = index // 10
    return {"color": f"C{index % 10}", "linestyle": ("-", "--", ":")[group % 3], "marker": ("o", "s", "^")[group % 3]}


def policy_groups(policies: Sequence[PolicyEntry]) -> dict[str, list[int]]:
    """The policies' indices by group: ``NAME/seed_S`` labels under ``NAME``, any other label alone."""
    groups: dict[str, list[int]] = {}
    for p, policy in enumerate(policies):
        name, _, seed = policy.label.rpartition("/")
        groups.setdefault(name if name and seed.startswith("seed_") else policy.label, []).append(p)
    return groups


def plot_median_band(ax: Any, x: np.ndarray, ys: np.ndarray, group: str, style: dict[str, Any]) -> Any:
    """One line for a group's rows ``ys`` (a seed each) against ``x``: their median, in a band from min to max.

    A group of one row is that row, with no band. Returns the line, for the legend.
    """
    y = np.median(ys, axis=0) if len(ys) > 1 else ys[0]
    label = group if len(ys) == 1 else f"{group} (median, band: {len(ys)} seeds)"
    (line,) = ax.plot(x, y, markersize=4, label=label, zorder=3, **style)
    if len(ys) > 1:
        ax.fill_between(x, ys.min(axis=0), ys.max(axis=0), color=line.get_color(), alpha=0.2, zorder=2)
    return line


def plot_axis(axis: Axis, values: Sequence[float], policies: Sequence[PolicyEntry],
              episodes: Sequence[Sequence[dict[str, Any]]], path: Path) -> None:
    """The 2x2 figure of one sweep: peak load, peak follower acceleration, time to steady state and J.

    Parameters
    ----------
    axis : Axis
        The swept condition.
    values : sequence of float
        Its values.
    policies : sequence of PolicyEntry
        The policies, one line each; the seeds of a study (labels ``NAME/seed_S``) one
        line, their median, in a band from the best to the worst seed.
    episodes : sequence of sequence of dict
        ``episodes[p][k]``: policy ``p`` at ``values[k]``.
    path : Path
        PNG file to write.
    """
    panels = (("max_tension_lbf", "peak tether load [lbf]"), ("max_follower_accel_g", "peak follower accel. [g]"),
              ("t_steady_s", "time to steady state [s]"), ("objective_J", "objective J [-]"))
    fig = Figure(figsize=(10.0, 7.5))
    grid = fig.subplots(2, 2, sharex=True)
    x = np.asarray(values, dtype=float)
    handles: list[Any] = []
    any_failed = False
    for ax, (key, ylabel) in zip(grid.flat, panels, strict=True):
        ax.axvspan(*axis.training, color="0.85", zorder=0)
        ax.axvline(axis.design, color="k", linestyle="--", linewidth=1.0, zorder=1)
        top = blended_transform_factory(ax.transData, ax.transAxes)
        for g, (group, members) in enumerate(policy_groups(policies).items()):
            ys = np.array([[float(e["metrics"][key]) if e["metrics"] is not None else np.nan for e in episodes[p]]
                           for p in members])
            line = plot_median_band(ax, x, ys, group, line_style(g))
            failed = np.isnan(ys).any(axis=0)
            if failed.any():
                any_failed = True
                ax.plot(x[failed], np.full(failed.sum(), 0.97), linestyle="none", marker="x", markersize=7,
                        color=line.get_color(), transform=top, clip_on=False, zorder=4)
            if key == panels[0][0]:
                handles.append(line)
        if key == "objective_J":
            ax.set_yscale("log")
        if axis.log:
            ax.set_xscale("log")
            ax.set_xticks(sorted({axis.low, axis.high, axis.design, *axis.training}))
            ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    for ax in grid[1]:
        ax.set_xlabel(axis.label)
    handles += [
        Patch(color="0.85", label="training range"),
        Line2D([], [], color="k", linestyle="--", linewidth=1.0, label="design point"),
    ]
    if any_failed:
        handles.append(Line2D([], [], color="0.3", linestyle="none", marker="x", label="diverged (top edge)"))
    fig.suptitle(f"{axis.label.split(' [')[0]} alone, other conditions at the design point")
    legend_below(fig, handles, width_in=10.0, panels_height_in=7.0, top=0.96)
    _save(fig, path)


def legend_below(fig: Figure, handles: Sequence[Any], width_in: float, panels_height_in: float,
                 top: float = 1.0) -> None:
    """Put the legend under the panels, growing the figure by its rows so that it covers no curve.

    As many columns as the longest label leaves room for across the width (about 0.075 in a
    character); the panels keep ``panels_height_in`` inches.
    """
    widest = max(len(h.get_label()) for h in handles)
    ncol = max(1, min(len(handles), int((width_in - 0.5) // (0.075 * widest + 0.6))))
    rows = -(-len(handles) // ncol)
    height = panels_height_in + 0.28 * rows
    fig.set_size_inches(width_in, height)
    fig.legend(handles=handles, loc="lower center", ncol=ncol, frameon=False)
    fig.tight_layout(rect=(0.0, (0.28 * rows + 0.15) / height, 1.0, top))


def plot_profile(policies: Sequence[PolicyEntry], episodes: Sequence[Sequence[dict[str, Any]]], path: Path) -> None:
    """The performance profile: each policy's sorted J over the scenario set (log y).

    Parameters
    ----------
    policies : sequence of PolicyEntry
        The policies, one line each; the seeds of a study (labels ``NAME/seed_S``) one line,
        the median of their sorted J, in a band from the best to the worst seed at each rank.
    episodes : sequence of sequence of dict
        ``episodes[p][i]``: policy ``p`` on scenario ``i`` of the set.
    path : Path
        PNG file to write.
    """
    fig = Figure()
    ax = fig.subplots()
    handles: list[Any] = []
    for g, (group, members) in enumerate(policy_groups(policies).items()):
        js = np.array([np.sort([episode_J(e) for e in episodes[p]]) for p in members])
        if js.shape[1] == 0:
            continue
        fraction = (np.arange(js.shape[1]) + 1) / js.shape[1]
        style = line_style(g)
        style["marker"] = style["marker"] if js.shape[1] <= 50 else None
        handles.append(plot_median_band(ax, fraction, js, group, style))
    ax.set_yscale("log")
    ax.set_xlabel("fraction of scenarios")
    ax.set_ylabel("objective J, sorted [-]")
    ax.set_title(f"Performance profile ({max((len(e) for e in episodes), default=0)} scenarios)")
    ax.grid(True, alpha=0.3)
    if handles:
        legend_below(fig, handles, width_in=10.0, panels_height_in=5.5)
    _save(fig, path)


def robustness(
    policies: str | Sequence[str | PolicyEntry],
    out_dir: str | Path,
    *,
    points: int = 8,
    scenarios: str = "validation",
    first: int | None = None,
    n_beads: int = 100,
    jobs: int = 2,
    env_id: str | None = None,
    verbose: bool = True,
    address: str | None = None,
) -> dict[str, Any]:
    """Fly every policy over the sweeps and the scenario set, and write the tables, figures and summary.

    Parameters
    ----------
    policies : str or sequence
        ``"none,llm,residual=models/residual.zip"``, its entries, or :class:`PolicyEntry` objects.
    out_dir : str or Path
        Folder of the outputs (made if needed).
    points : int
        Values per axis.
    scenarios : str
        The scenario set flown besides the sweeps (:func:`agents.scenarios.scenario_set`).
    first : int, optional
        Fly only its first ``first`` scenarios.
    n_beads : int
        Tether beads of the env.
    jobs : int
        Worker processes.
    env_id : str, optional
        Registered env id (a trained model's own by default; scenarios are pinned through reset options).
    verbose : bool
        Print progress and the summary table.
    address : str, optional
        Run on this Ray cluster (``"local"``: start one here) instead of the local pool.

    Returns
    -------
    dict
        The content of ``summary.json``.
    """
    if points < 1:
        raise ValueError(f"points must be at least 1, got {points}")
    if jobs < 1:
        raise ValueError(f"jobs must be at least 1, got {jobs}")
    entries: list[PolicyEntry] = []
    items: list[str | PolicyEntry] = [policies] if isinstance(policies, str) else list(policies)
    for item in items:
        entries += [item] if isinstance(item, PolicyEntry) else parse_policies(item)
    if len({p.label for p in entries}) != len(entries):
        raise ValueError(f"policy labels must be unique, got {[p.label for p in entries]}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    base = DESIGN_POINT.replace(n_beads=n_beads)
    sweep = [(axis, value) for axis in AXES for value in axis.values(points)]
    tests = scenario_set(scenarios, first=first, n_beads=n_beads)
    near = neighbourhood(base)
    cases = [axis.scenario(value, base) for axis, value in sweep] + tests + [base] + [c[2] for c in near]
    if verbose:
        print(f"{len(entries)} policies x {len(cases)} scenarios ({len(sweep)} on the axes, {len(tests)} of "
              f"{scenarios}, {1 + len(near)} at and around the design point), {n_beads} beads, {jobs} jobs", flush=True)
    t0 = time.perf_counter()
    flown = fly_all(entries, cases, n_beads=n_beads, jobs=jobs, env_id=env_id, address=address)
    wall = time.perf_counter() - t0
    on_axes = [eps[:len(sweep)] for eps in flown]
    on_tests = [eps[len(sweep):len(sweep) + len(tests)] for eps in flown]
    at_point = [eps[len(sweep) + len(tests)] for eps in flown]
    around = [eps[len(sweep) + len(tests) + 1:] for eps in flown]

    metric_fields = [*METRICS, "diverged"]
    axis_rows = []
    for policy, eps in zip(entries, on_axes, strict=True):
        for (axis, value), episode in zip(sweep, eps, strict=True):
            axis_rows.append({"policy": policy.label, "axis": axis.name, "value": value,
                              **{k: float(episode["scenario"][k]) for k in CONDITIONS}, **episode_row(episode)})
    write_csv(out / "axes.csv", axis_rows, ["policy", "axis", "value", *CONDITIONS, *metric_fields])
    test_rows = []
    for policy, eps in zip(entries, on_tests, strict=True):
        for i, episode in enumerate(eps):
            test_rows.append({"policy": policy.label, "scenario": i,
                              **{k: float(episode["scenario"][k]) for k in CONDITIONS}, **episode_row(episode)})
    write_csv(out / "scenarios.csv", test_rows, ["policy", "scenario", *CONDITIONS, *metric_fields])
    point_rows = []
    for policy, point, eps in zip(entries, at_point, around, strict=True):
        for (name, step), episode in zip([(None, None)] + [c[:2] for c in near], [point, *eps], strict=True):
            point_rows.append({"policy": policy.label, "condition": name, "step": step,
                               **{k: float(episode["scenario"][k]) for k in CONDITIONS}, **episode_row(episode)})
    write_csv(out / "design_point.csv", point_rows, ["policy", "condition", "step", *CONDITIONS, *metric_fields])

    for axis in AXES:
        idx = [k for k, (a, _) in enumerate(sweep) if a is axis]
        plot_axis(axis, [sweep[k][1] for k in idx], entries, [[eps[k] for k in idx] for eps in on_axes],
                  out / f"axis_{axis.name}.png")
    plot_profile(entries, on_tests, out / "scenarios_J.png")

    per_policy = summarize_set(entries, on_tests)
    per_policy_point = summarize_design_point(entries, at_point, around)
    table = summary_markdown(per_policy, len(tests)) + "\n" + design_point_markdown(per_policy_point)
    summary = {
        "command": "python -m agents.robustness",
        "env_id": env_id,
        "n_beads": n_beads,
        "points": points,
        "scenarios": scenarios,
        "n_scenarios": len(tests),
        "jobs": jobs,
        "wall_time_s": round(wall, 2),
        "diverged_J": DIVERGED_J,
        "axes": {a.name: {"values": a.values(points), "training_range": list(a.training), "design": a.design}
                 for a in AXES},
        "policies": per_policy,
        "design_point": {"neighbourhood_steps": list(NEIGHBOURHOOD_STEPS), "policies": per_policy_point},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    (out / "summary.md").write_text(f"# Robustness: the {scenarios} set and the design point\n\n{table}")
    if verbose:
        print(table)
        print(f"flown in {wall:.1f} s; wrote {out}", flush=True)
    return summary


def main(argv: Sequence[str] | None = None) -> int:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m agents.robustness", description=__doc__.splitlines()[0])
    parser.add_argument("--policies", required=True,
                        help="comma-separated SPEC or LABEL=SPEC: none, llm, lrm, taper, LAW:NAME, PATH.zip")
    parser.add_argument("--out", type=Path, required=True, help="output folder")
    parser.add_argument("--points", type=int, default=8, help="values per axis (default 8)")
    parser.add_argument("--scenarios", default="validation",
                        help="scenario set flown besides the sweeps: validation (default), test or seed:N:COUNT")
    parser.add_argument("--first", type=int, default=None, help="fly only the first K scenarios of the set")
    parser.add_argument("--n-beads", type=int, default=100, help="tether beads (default 100)")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--env", default=None, help="registered env id (default: a trained model's own)")
    parser.add_argument("--ray", default=None, metavar="ADDRESS",
                        help="run on this Ray cluster ('auto', 'ray://head:10001'; 'local' starts one here)")
    args = parser.parse_args(argv)
    summary = robustness(args.policies, args.out, points=args.points, scenarios=args.scenarios, first=args.first,
                         n_beads=args.n_beads, jobs=args.jobs, env_id=args.env, address=args.ray)
    summary["command"] = command_line("agents.robustness", argv)
    (args.out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The learned brakes against the fixed laws and the oracle, reported as the field reports RL results.

``python -m agents.report --controllers LABEL=PATH[,LABEL=PATH...] [--laws SPEC,...]
[--privileged-laws SPEC,...] [--scenarios test] [--first K] [--oracle docs/oracle/oracle.json] [--n-beads 100]
[--jobs 2] [--ray ADDRESS] [--out docs/report]``

A *controller* is one training configuration trained with several seeds. ``PATH`` is a
study folder of :mod:`agents.seeds` (each seed's kept model is
``seed_S/<algo>/<env>_1/best_model.zip``, the evaluation with the lowest mean J on the
validation scenarios), one model ``.zip`` (a single seed) or a pattern of them
(``models/*.zip``: a seed each); ``slew:D:PATH`` flies each of them with its action moved at
most ``D`` per control step (:mod:`agents.slew`). A fixed law (``--laws``,
by default the LLM, the LRM and the taper, each designed over the distribution and at
the paper's design point) flies as the env's passive law, at its best.

Every seed of every controller and every fixed law flies the same pinned scenarios
(``--scenarios``, the sealed ``test`` set by default, ``--first K`` of them) and the
paper's design point, through :func:`agents.robustness.fly_all` (a local pool or a Ray
cluster). Each policy's flights are kept in ``OUT/flights/`` with what made them (the
specification, a digest of the model's files (its weights, configuration and
normalisation statistics), one of the code and data that fly it
(:func:`package_digest`), the scenarios), so a rerun flies only what changed. From them,
for each controller and each fixed law:

- the mean and the interquartile mean (IQM) of J, with 95 % stratified-bootstrap
  intervals over seeds (``rliable``; a fixed law is one deterministic run, its interval
  a point), the median, 90th percentile and worst J over every seed and scenario, and the
  median and worst seed's mean J;
- the win rate (the fraction of seed-scenario pairs with a lower J) against each fixed law
  and against the best fixed law on each scenario;
- beside the fixed laws, the *privileged* laws (``--privileged-laws``, by default
  ``taper:scheduled``, the taper with R1 set from the scenario's conditions,
  :mod:`tether_env.schedule`): every figure, and a column of the win rates, but never the
  best fixed law, which is drawn from the passive designs alone;
- the regret against the oracle (:mod:`agents.oracle`, on the scenarios its file covers):
  ``J - J_oracle`` and ``J / J_oracle``, as a distribution, and how often it beats it;
- the mean of each of J's four terms (Eq. 15), to say where a difference lies, and the
  relative regret by quartile of each scenario condition;
- J at the design point, beside the LLM designed there.

The *best learned brake* is the controller with the lowest mean J on the validation
scenarios of its training (each seed's kept evaluation), never a test-set figure. The
report checks issue 14's targets on it. ``OUT/report.json`` holds every figure,
``OUT/report.md`` the tables, ``OUT/performance_profile.png`` the fraction of seed-scenario
pairs below each J (``rliable``'s score distributions, with their intervals) and
``OUT/regret.png`` the distribution of ``J / J_oracle``.

Written here because rliable aggregates a score matrix but knows nothing of the pinned
scenarios, the fixed laws' yardsticks or the oracle; this module joins them.
"""

from __future__ import annotations

import argparse
import ast
import glob
import hashlib
import json
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from tether_env.metrics import DIVERGED_J
from tether_env.provenance import command_line

from .evaluate import episode_J, evaluate
from .pool import check_jobs
from .robustness import PolicyEntry, fly_all, legend_below, line_style
from .scenarios import CONDITIONS, scenario_set
from .seeds import BOOTSTRAP_REPS, bootstrap_intervals, interval_estimates, kept_models
from .slew import parse_slew, slew_prefix
from .trained import model_files

DEFAULT_LAWS = ("llm:distribution", "lrm:distribution", "taper:distribution",
                "llm:design_point", "lrm:design_point", "taper:design_point")
"""The fixed laws of the report: each designable law designed over the distribution and at the design point."""
PRIVILEGED_LAWS = ("taper:scheduled",)
"""The report's scheduled laws: set per scenario from its conditions, so flown beside the fixed laws, not among
the passive designs a controller's "best fixed law" is drawn from."""
YARDSTICK = "taper:distribution"
"""The fixed law the targets measure against: the best distribution-wide design."""
DESIGN_POINT_LAW = "llm:design_point"
"""The law the design-point target measures against: the LLM designed there."""
TERMS = ("J_accel", "J_steady", "J_load", "J_miss")
"""J's four terms (Eq. 15)."""
RATIO_AXIS_MAX = 20.0
"""Right end of ``regret.png``'s axis of ``J / J_oracle``: the laws far off the oracle run past it."""
FIGURE_WIDTH_IN, FIGURE_PANEL_HEIGHT_IN = 8.0, 4.5
"""Width and panel height of ``performance_profile.png`` and ``regret.png`` [in]; the legend adds rows."""
LAW_KINDS = ("fixed law", "privileged law")
"""The ``kind`` of a law in ``report.json``: a passive design, or a scheduled one that reads the conditions."""
OUT_DIR = Path("docs/report")


@dataclass(frozen=True)
class Controller:
    """One training configuration: its seeds' kept models and their validation figure."""

    label: str
    models: tuple[str, ...]
    """Each seed's kept model (``.zip``), or its ``slew:D:`` specification."""
    seeds: tuple[str, ...]
    """Each seed's name (``seed_S``, or the model's stem)."""
    validation_J: float | None
    """Mean over seeds of each kept model's mean J on its training's validation scenarios (None: no record)."""


def _evaluation_record(model: Path) -> dict[str, Any] | None:
    """The model's training evaluations (its run's ``evaluations.json``, or a sibling's), None if there are none."""
    for candidate in (model.parent / "evaluations.json", model.with_name(model.stem + ".evaluations.json")):
        if candidate.is_file():
            record: dict[str, Any] = json.loads(candidate.read_text())
            if record["evaluations"]:
                return record
    return None


def kept_validation_J(model: Path) -> float | None:
    """The lowest mean J of the model's training evaluations: the kept model's on its validation scenarios."""
    record = _evaluation_record(model)
    return None if record is None else float(min(e["objective_J_mean"] for e in record["evaluations"]))


def slewed_validation_J(spec: str, model: Path) -> float | None:
    """A slew-limited model's mean J on its training's validation scenarios (the first of the set), flown so."""
    record = _evaluation_record(model)
    if record is None:
        return None
    out = evaluate(spec, "validation", first=len(record["scenarios"]))
    return float(np.mean([episode_J(e) for e in out["episodes"]]))


def _mean_over_seeds(scores: Sequence[float | None]) -> float | None:
    """The mean of each seed's validation figure, None if a seed has none (the controller cannot be ranked)."""
    known = [s for s in scores if s is not None]
    return float(np.mean(known)) if len(known) == len(scores) else None


def load_controller(label: str, path: str | Path) -> Controller:
    """A controller from a seeds study folder, a model ``.zip`` or a pattern of them (module docstring)."""
    if (slew := parse_slew(str(path))) is not None:
        inner = load_controller(label, slew[1])
        specs = tuple(slew_prefix(slew[0]) + m for m in inner.models)
        slewed = [slewed_validation_J(s, Path(m)) for s, m in zip(specs, inner.models, strict=True)]
        return Controller(label, specs, inner.seeds, _mean_over_seeds(slewed))
    path = Path(path)
    if path.suffix == ".zip":
        models = sorted(Path(m) for m in glob.glob(str(path))) if glob.has_magic(str(path)) else [path]
        if not models or not all(m.is_file() for m in models):
            raise ValueError(f"controller {label}: no model file {path}")
        seeds = [m.stem for m in models]
    else:
        try:
            kept = kept_models(path)
        except ValueError as err:
            raise ValueError(f"controller {label}: {err}") from err
        seeds, models = [k[0] for k in kept], [k[1] for k in kept]
    scores = [kept_validation_J(m) for m in models]
    return Controller(label, tuple(str(m) for m in models), tuple(seeds), _mean_over_seeds(scores))


def parse_controllers(text: str) -> list[Controller]:
    """Controllers from ``LABEL=PATH,LABEL=PATH``; labels must be unique."""
    out = []
    for item in (i.strip() for i in text.split(",") if i.strip()):
        if "=" not in item:
            raise ValueError(f"--controllers entries must be LABEL=PATH, got {item!r}")
        label, path = (s.strip() for s in item.split("=", 1))
        out.append(load_controller(label, path))
    labels = [c.label for c in out]
    if len(set(labels)) != len(labels):
        raise ValueError(f"controller labels must be unique, got {labels}")
    return out


def flight_modules(root: str = "evaluate") -> list[Path]:
    """The files of :mod:`agents` that fly a policy: ``root`` and every module it imports, in turn.

    ``root`` is the module of :func:`agents.evaluate.evaluate`. Read from the ``import``
    statements (those inside functions too), so a module the flights come to import joins
    the digest by itself, and one they do not (the report, the plots, training) can change
    without flying the report again.
    """
    folder = Path(__file__).parent
    found: list[Path] = []
    todo = [root]
    while todo:
        file = folder / f"{todo.pop()}.py"
        if file in found:
            continue
        found.append(file)
        for node in ast.walk(ast.parse(file.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                names = [node.module] if node.module else [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom | ast.Import):
                modules = [node.module or ""] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]
                names = [m.removeprefix("agents.") for m in modules if m.startswith("agents.")]
            else:
                continue
            todo += [name for name in names if (folder / f"{name}.py").is_file()]
    return sorted(found)


def package_digest() -> str:
    """sha256 over what flies a policy: ``tether_env``, :func:`flight_modules` and ``agents/data``.

    Any change to the physics, a law, a design, the scenario sets or the evaluation loop
    changes it, so flights on file are flown again; a change to the report, the plots or
    training does not.
    """
    import tether_env

    package = Path(tether_env.__file__).parent
    agents = Path(__file__).parent
    files = [f for f in sorted(package.rglob("*")) if f.is_file() and f.suffix in (".py", ".json", ".yml")]
    files += flight_modules() + sorted((agents / "data").glob("*.json"))
    digest = hashlib.sha256()
    for file in files:
        root = package if file.is_relative_to(package) else agents
        digest.update(f"{root.name}/{file.relative_to(root)}".encode())
        digest.update(file.read_bytes())
    return digest.hexdigest()


def _digest(spec: str) -> str | None:
    """sha256 over a model's files, :func:`agents.trained.model_files` (None for a fixed law's specification)."""
    slew = parse_slew(spec)
    path = Path(spec if slew is None else slew[1])
    if path.suffix != ".zip":
        return None
    digest = hashlib.sha256()
    for file in model_files(path).paths():
        digest.update(file.name.encode())
        digest.update(file.read_bytes())
    return digest.hexdigest()


def _flight(episode: dict[str, Any]) -> dict[str, Any]:
    """What the report keeps of an episode: J, its terms and the scenario."""
    metrics = episode["metrics"]
    return {"scenario": episode["scenario"], "objective_J": episode_J(episode),
            **{t: (None if metrics is None else float(metrics[t])) for t in TERMS}}


def fly_policies(entries: Sequence[PolicyEntry], spec: str, first: int | None, n_beads: int, out: Path,
                 jobs: int, address: str | None) -> dict[str, dict[str, Any]]:
    """Each policy's flights on the scenarios and at the design point, from ``out/flights/`` where they match."""
    cases = scenario_set(spec, first=first, n_beads=n_beads) + scenario_set("design_point", n_beads=n_beads)
    folder = out / "flights"
    folder.mkdir(parents=True, exist_ok=True)
    flights: dict[str, dict[str, Any]] = {}
    todo = []
    package = package_digest()
    for entry in entries:
        key = {"spec": entry.spec, "sha256": _digest(entry.spec), "package": package, "scenarios": spec,
               "first": first, "n_beads": n_beads}
        file = folder / (re.sub(r"[^A-Za-z0-9_.-]+", "_", entry.label) + ".json")
        if file.is_file() and json.loads(file.read_text())["key"] == key:
            flights[entry.label] = json.loads(file.read_text())
        else:
            todo.append((entry, key, file))
    episodes = fly_all([e for e, _, _ in todo], cases, n_beads=n_beads, jobs=jobs, address=address)
    for (entry, key, file), flown in zip(todo, episodes, strict=True):
        record = {"key": key, "label": entry.label, "flights": [_flight(e) for e in flown[:-1]],
                  "design_point": _flight(flown[-1])}
        file.write_text(json.dumps(record, indent=1) + "\n")
        flights[entry.label] = record
    return flights


def _quantiles(values: np.ndarray) -> dict[str, float]:
    return {"mean": float(values.mean()), "median": float(np.median(values)),
            "p90": float(np.percentile(values, 90)), "worst": float(values.max())}


def oracle_J(oracle: dict[str, Any], scenarios: Sequence[dict[str, float]]) -> np.ndarray:
    """The oracle's J on the report's first scenarios, which must be the oracle's, in its order."""
    rows = oracle["scenarios"]
    if len(rows) > len(scenarios):
        raise ValueError(f"the oracle covers {len(rows)} scenarios, the report flies {len(scenarios)}")
    for i, row in enumerate(rows):
        ours = scenarios[i]
        if any(not np.isclose(row["scenario"][c], ours[c], rtol=1e-12) for c in CONDITIONS):
            raise ValueError(f"the oracle's scenario {i} is not the report's: its file was made on another set")
    return np.array([r["oracle_J"] for r in rows], dtype=float)


def policy_figures(scores: np.ndarray, terms: dict[str, np.ndarray], laws: dict[str, np.ndarray],
                   oracle: np.ndarray | None, conditions: dict[str, np.ndarray], seed_names: Sequence[str],
                   best_of: Sequence[str] | None = None) -> dict:
    """Every figure of one policy from its seeds-by-scenarios J matrix (see the module docstring).

    The best fixed law on each scenario is drawn from ``best_of`` (default: every law of ``laws``).
    """
    per_seed = scores.mean(axis=1)
    pool = [laws[n] for n in (laws if best_of is None else best_of) if n in laws]
    best_fixed = np.min(np.stack(pool), axis=0) if pool else np.full(scores.shape[1], np.inf)
    out: dict[str, Any] = {
        "seeds": list(seed_names),
        "objective_J": interval_estimates(scores),
        "pooled": _quantiles(scores.ravel()),
        "median_seed_J_mean": float(np.median(per_seed)),
        "worst_seed_J_mean": float(per_seed.max()),
        "per_seed_J_mean": [float(v) for v in per_seed],
        "win_rate": {law: float(np.mean(scores < j)) for law, j in laws.items()},
        "win_rate_best_fixed": float(np.mean(scores < best_fixed)),
        "terms_mean": {t: float(np.nanmean(v)) for t, v in terms.items()},
        "diverged": int(np.sum(scores >= DIVERGED_J)),
    }
    if oracle is not None:
        n = oracle.size
        regret = scores[:, :n] - oracle
        ratio = scores[:, :n] / oracle
        out["regret"] = {"n_scenarios": n, "J_mean_on_oracle_scenarios": float(scores[:, :n].mean()),
                         "difference": _quantiles(regret.ravel()), "ratio": _quantiles(ratio.ravel()),
                         "beats_oracle": float(np.mean(regret < 0.0)),
                         "ratio_by_condition_quartile": {
                             c: _by_quartile(v[:n], ratio) for c, v in conditions.items()}}
    return out


def _by_quartile(values: np.ndarray, ratio: np.ndarray) -> list[dict[str, float]]:
    """Mean ``J / J_oracle`` of the scenarios in each quartile of one condition."""
    edges = np.quantile(values, [0.0, 0.25, 0.5, 0.75, 1.0])
    bins = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, 3)
    return [{"low": float(edges[q]), "high": float(edges[q + 1]),
             "ratio_mean": float(ratio[:, bins == q].mean()) if np.any(bins == q) else float("nan")}
            for q in range(4)]


def targets(report: dict[str, Any]) -> list[dict[str, Any]]:
    """Issue 14's targets on the best learned brake (lowest validation mean J): each with its figures.

    None without a learned brake or without :data:`YARDSTICK` among the fixed laws.
    """
    best = report.get("best_learned")
    if best is None or YARDSTICK not in report["policies"]:
        return []
    figures = report["policies"][best]
    yard = report["policies"][YARDSTICK]["objective_J"]["mean"]["value"]
    mean = figures["objective_J"]["mean"]
    checks = [{"target": f"mean J at most 0.5 times {YARDSTICK}'s", "value": mean["value"], "bound": 0.5 * yard},
              {"target": f"upper end of the 95 % interval below {YARDSTICK}'s mean", "value": mean["high"],
               "bound": yard},
              {"target": "wins at least 90 % against the best fixed law on each scenario",
               "value": figures["win_rate_best_fixed"], "bound": 0.9, "higher_is_better": True}]
    if "regret" in figures:
        checks.insert(0, {"target": "mean J at most the oracle's on the oracle's scenarios",
                          "value": figures["regret"]["J_mean_on_oracle_scenarios"],
                          "bound": report["oracle"]["J_mean"]})
    if DESIGN_POINT_LAW in report["policies"]:
        checks.append({"target": f"J at the design point at most 1.05 times {DESIGN_POINT_LAW}'s",
                       "value": float(np.mean(figures["design_point_J"])),
                       "bound": 1.05 * report["policies"][DESIGN_POINT_LAW]["design_point_J"][0]})
    for c in checks:
        higher = c.pop("higher_is_better", False)
        c["met"] = bool(c["value"] >= c["bound"]) if higher else bool(c["value"] <= c["bound"])
    return checks


def against_laws(report: dict[str, Any]) -> dict[str, dict[str, dict[str, Any]]]:
    """Each controller against each fixed law: mean and IQM J with intervals wholly below the law's, and seed counts.

    ``mean_below`` (``iqm_below``): the upper end of the controller's 95 % interval lies
    below the lower end of the law's (a point, for a deterministic law), so the two do not
    overlap. ``seeds_below_mean``: how many seeds have a mean J below the law's.
    """
    policies = report["policies"]
    laws = [n for n, p in policies.items() if p["kind"] in LAW_KINDS]
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for name, p in policies.items():
        if p["kind"] != "controller":
            continue
        mine, seeds = p["objective_J"], p["per_seed_J_mean"]
        out[name] = {}
        for law in laws:
            theirs = policies[law]["objective_J"]
            out[name][law] = {"mean_below": bool(mine["mean"]["high"] < theirs["mean"]["low"]),
                              "iqm_below": bool(mine["iqm"]["high"] < theirs["iqm"]["low"]),
                              "seeds_below_mean": int(sum(j < theirs["mean"]["value"] for j in seeds)),
                              "n_seeds": len(seeds)}
    return out


def build_report(controllers: Sequence[Controller], laws: Sequence[str], flights: dict[str, dict[str, Any]],
                 oracle: dict[str, Any] | None, scenario_spec: str, privileged: Sequence[str] = ()) -> dict[str, Any]:
    """Every figure of ``report.json`` from the flights: the fixed ``laws`` and the ``privileged`` scheduled ones."""
    passive = list(laws)
    laws = [*passive, *privileged]
    groups = {c.label: [f"{c.label}/{s}" for s in c.seeds] for c in controllers} | {law: [law] for law in laws}
    first = flights[groups[laws[0]][0]]["flights"]
    scenarios = [f["scenario"] for f in first]
    conditions = {c: np.array([s[c] for s in scenarios]) for c in CONDITIONS}
    law_J = {law: np.array([f["objective_J"] for f in flights[law]["flights"]]) for law in laws}
    oracle_scores = oracle_J(oracle, scenarios) if oracle is not None else None
    policies: dict[str, Any] = {}
    for name, labels in groups.items():
        scores = np.array([[f["objective_J"] for f in flights[lab]["flights"]] for lab in labels])
        terms = {t: np.array([[np.nan if f[t] is None else f[t] for f in flights[lab]["flights"]] for lab in labels])
                 for t in TERMS}
        seeds = [lab.split("/", 1)[-1] for lab in labels]
        policies[name] = policy_figures(scores, terms, {k: v for k, v in law_J.items() if k != name},
                                        oracle_scores, conditions, seeds, best_of=passive)
        policies[name]["design_point_J"] = [flights[lab]["design_point"]["objective_J"] for lab in labels]
        policies[name]["kind"] = ("fixed law" if name in passive else "privileged law" if name in privileged
                                  else "controller")
    learned = [c for c in controllers if c.validation_J is not None]
    report: dict[str, Any] = {
        "scenarios": scenario_spec, "n_scenarios": len(scenarios), "bootstrap_reps": BOOTSTRAP_REPS,
        "controllers": {c.label: {"models": list(c.models), "validation_J_mean": c.validation_J} for c in controllers},
        "best_learned": min(learned, key=lambda c: c.validation_J or 0.0).label if learned else None,
        "policies": policies,
    }
    if oracle is not None and oracle_scores is not None:
        report["oracle"] = {"n_scenarios": int(oracle_scores.size), "J_mean": float(oracle_scores.mean()),
                            "J_median": float(np.median(oracle_scores)), "command": oracle.get("command")}
    report["against_laws"] = against_laws(report)
    report["targets"] = targets(report)
    return report


def _g(x: float | None) -> str:
    return "-" if x is None or (isinstance(x, float) and np.isnan(x)) else f"{x:.4g}"


def markdown(report: dict[str, Any]) -> str:
    """The report's tables."""
    lines = [f"On {report['n_scenarios']} scenarios of `{report['scenarios']}`; intervals are 95 % stratified "
             f"bootstrap over seeds ({report['bootstrap_reps']} resamples, rliable).", "",
             "| policy | seeds | mean J (95 % CI) | IQM J (95 % CI) | median | p90 | worst | worst seed | "
             "wins vs best fixed | J at design point |", "|---|---|---|---|---|---|---|---|---|---|"]
    for name, p in report["policies"].items():
        m, q = p["objective_J"]["mean"], p["objective_J"]["iqm"]
        lines.append(f"| `{name}` | {len(p['seeds'])} | {_g(m['value'])} ({_g(m['low'])}-{_g(m['high'])}) | "
                     f"{_g(q['value'])} ({_g(q['low'])}-{_g(q['high'])}) | {_g(p['pooled']['median'])} | "
                     f"{_g(p['pooled']['p90'])} | {_g(p['pooled']['worst'])} | {_g(p['worst_seed_J_mean'])} | "
                     f"{100 * p['win_rate_best_fixed']:.0f} % | {_g(float(np.mean(p['design_point_J'])))} |")
    laws = [n for n, p in report["policies"].items() if p["kind"] in LAW_KINDS]
    lines += ["", "Win rate (fraction of seed-scenario pairs with a lower J) against each fixed law:", "",
              "| policy | " + " | ".join(f"`{law}`" for law in laws) + " |", "|---" * (len(laws) + 1) + "|"]
    for name, p in report["policies"].items():
        lines.append(f"| `{name}` | " + " | ".join("-" if law == name else f"{100 * p['win_rate'][law]:.0f} %"
                                                   for law in laws) + " |")
    if report["against_laws"]:
        lines += ["", "Each controller against each fixed law: is its 95 % interval of the mean (of the IQM) wholly "
                  "below the law's, and how many seeds have a lower mean J:", "",
                  "| controller | fixed law | mean J below, apart | IQM J below, apart | seeds below its mean |",
                  "|---|---|---|---|---|"]
        yes = {True: "yes", False: "no"}
        lines += [f"| `{name}` | `{law}` | {yes[c['mean_below']]} | {yes[c['iqm_below']]} | "
                  f"{c['seeds_below_mean']} of {c['n_seeds']} |"
                  for name, by_law in report["against_laws"].items() for law, c in by_law.items()]
    lines += ["", "Mean of each term of J (Eq. 15):", "", "| policy | " + " | ".join(TERMS) + " |",
              "|---" * (len(TERMS) + 1) + "|"]
    lines += [f"| `{n}` | " + " | ".join(_g(p["terms_mean"][t]) for t in TERMS) + " |"
              for n, p in report["policies"].items()]
    if "oracle" in report:
        o = report["oracle"]
        lines += ["", f"Regret against the oracle on its {o['n_scenarios']} scenarios "
                  f"(oracle mean J {_g(o['J_mean'])}, median {_g(o['J_median'])}):", "",
                  "| policy | mean J there | J / J_oracle: mean | median | p90 | worst | beats the oracle |",
                  "|---|---|---|---|---|---|---|"]
        for name, p in report["policies"].items():
            r = p["regret"]["ratio"]
            lines.append(f"| `{name}` | {_g(p['regret']['J_mean_on_oracle_scenarios'])} | {_g(r['mean'])} | "
                         f"{_g(r['median'])} | {_g(r['p90'])} | {_g(r['worst'])} | "
                         f"{100 * p['regret']['beats_oracle']:.0f} % |")
    best = report["best_learned"]
    if best is not None:
        validation = report["controllers"][best]["validation_J_mean"]
        lines += ["", f"Best learned brake (lowest validation mean J, {_g(validation)}): `{best}`.", "",
                  "| target | value | bound | met |", "|---|---|---|---|"]
        lines += [f"| {t['target']} | {_g(t['value'])} | {_g(t['bound'])} | {'yes' if t['met'] else 'no'} |"
                  for t in report["targets"]]
        if "regret" in report["policies"][best]:
            lines += ["", f"`{best}`: mean J / J_oracle by quartile of each condition:", "",
                      "| condition | Q1 | Q2 | Q3 | Q4 |", "|---|---|---|---|---|"]
            for c, quartiles in report["policies"][best]["regret"]["ratio_by_condition_quartile"].items():
                lines.append(f"| {c} | " + " | ".join(f"{_g(q['ratio_mean'])} ({_g(q['low'])}-{_g(q['high'])})"
                                                    for q in quartiles) + " |")
    return "\n".join(lines) + "\n"


def figures(report: dict[str, Any], flights: dict[str, dict[str, Any]], groups: dict[str, list[str]],
            out: Path, oracle: np.ndarray | None) -> None:
    """``performance_profile.png`` (rliable score distributions, their intervals, the oracle dashed), ``regret.png``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from rliable import library

    scores = {n: np.array([[f["objective_J"] for f in flights[lab]["flights"]] for lab in labs])
              for n, labs in groups.items()}
    all_j = np.concatenate([s.ravel() for s in scores.values()])
    thresholds = np.geomspace(max(all_j.min(), 1e-3), min(all_j.max(), DIVERGED_J), 60)
    # rliable counts scores above a threshold: -log10 J > -log10 t is J < t
    profiles, cis = bootstrap_intervals({n: -np.log10(s) for n, s in scores.items()},
                                        lambda x: library.score_distributions(x, -np.log10(thresholds)))
    # a colour and line style each (more policies than colours), the legend under the panel
    styles = {name: {k: v for k, v in line_style(i).items() if k != "marker"} for i, name in enumerate(scores)}
    fig = Figure()
    ax = fig.add_subplot()
    for name in scores:
        ax.plot(thresholds, profiles[name], label=name, **styles[name])
        ax.fill_between(thresholds, cis[name][0], cis[name][1], color=styles[name]["color"], alpha=0.2)
    if oracle is not None:
        ax.plot(thresholds, [np.mean(oracle < t) for t in thresholds], "k--", label=f"oracle ({oracle.size} scenarios)")
    ax.set(xscale="log", xlabel="J", ylabel="fraction of seed-scenario pairs below J",
           title=f"Performance profiles on {report['n_scenarios']} scenarios of {report['scenarios']}")
    legend_below(fig, ax.get_lines(), FIGURE_WIDTH_IN, FIGURE_PANEL_HEIGHT_IN)
    FigureCanvasAgg(fig).print_png(out / "performance_profile.png")
    if oracle is None:
        return
    fig = Figure()
    ax = fig.add_subplot()
    for name, s in scores.items():
        ratio = np.sort((s[:, :oracle.size] / oracle).ravel())
        ax.plot(ratio, np.arange(1, ratio.size + 1) / ratio.size, label=name, **styles[name])
    ax.axvline(1.0, color="k", lw=0.8, ls="--")
    ax.set(xscale="log", xlim=(0.5, RATIO_AXIS_MAX), xlabel="J / J_oracle", ylabel="fraction of seed-scenario pairs",
           title=f"Regret against the oracle on {oracle.size} scenarios (axis cut at {RATIO_AXIS_MAX:g})")
    legend_below(fig, ax.get_lines()[:len(scores)], FIGURE_WIDTH_IN, FIGURE_PANEL_HEIGHT_IN)
    FigureCanvasAgg(fig).print_png(out / "regret.png")


def main(argv: Sequence[str] | None = None) -> int:
    """Command line (see the module docstring)."""
    parser = argparse.ArgumentParser(prog="python -m agents.report", description=__doc__.splitlines()[0])
    parser.add_argument("--controllers", default="", help="LABEL=PATH,...: a seeds study folder or a model .zip each")
    parser.add_argument("--laws", default=",".join(DEFAULT_LAWS), help="fixed laws (default: %(default)s)")
    parser.add_argument("--privileged-laws", default=",".join(PRIVILEGED_LAWS),
                        help="scheduled laws flown beside them, not among the best fixed law's (default: %(default)s)")
    parser.add_argument("--scenarios", default="test", help="scenario set (default test, the sealed one)")
    parser.add_argument("--first", type=int, default=None, help="the first K scenarios of the set")
    parser.add_argument("--oracle", type=Path, default=Path("docs/oracle/oracle.json"),
                        help="the oracle's file (default docs/oracle/oracle.json; skipped if missing)")
    parser.add_argument("--n-beads", type=int, default=100, help="tether beads (default 100)")
    parser.add_argument("--jobs", type=int, default=2, help="local worker processes (default 2)")
    parser.add_argument("--ray", default=None, metavar="ADDRESS", help="fly on this Ray cluster")
    parser.add_argument("--out", type=Path, default=OUT_DIR, help=f"output folder (default {OUT_DIR})")
    args = parser.parse_args(argv)
    check_jobs(args.jobs)
    try:
        controllers = parse_controllers(args.controllers)
        laws = [law.strip() for law in args.laws.split(",") if law.strip()]
        privileged = [law.strip() for law in args.privileged_laws.split(",") if law.strip()]
        if not laws:
            raise ValueError("--laws: at least one fixed law is needed as a yardstick")
    except ValueError as err:
        parser.error(str(err))
    entries = [PolicyEntry(f"{c.label}/{s}", m) for c in controllers for s, m in zip(c.seeds, c.models, strict=True)]
    entries += [PolicyEntry(law, law) for law in (*laws, *privileged)]
    args.out.mkdir(parents=True, exist_ok=True)
    flights = fly_policies(entries, args.scenarios, args.first, args.n_beads, args.out, args.jobs, args.ray)
    oracle = json.loads(args.oracle.read_text()) if args.oracle.is_file() else None
    report = build_report(controllers, laws, flights, oracle, args.scenarios, privileged)
    report["command"] = command_line("agents.report", argv)
    (args.out / "report.json").write_text(json.dumps(report, indent=1) + "\n")
    (args.out / "report.md").write_text(markdown(report))
    groups = {c.label: [f"{c.label}/{s}" for s in c.seeds] for c in controllers}
    groups |= {law: [law] for law in (*laws, *privileged)}
    oracle_scores = None if oracle is None else np.array([r["oracle_J"] for r in oracle["scenarios"]])
    figures(report, flights, groups, args.out, oracle_scores)
    print(markdown(report), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())

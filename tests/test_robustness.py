"""The robustness study (agents.robustness)."""

import csv
import json
import math

import pytest

import tether_env as te
from agents import robustness as rb
from agents.scenarios import load_set
from tether_env.design import law_from_spec
from tether_env.metrics import DIVERGED_J

POLICIES = "none,llm:design_point,taper:design_point"
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def read_csv(path):
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


# -- the robustness study --------------------------------------------------------------------
def test_parse_policies_labels_and_modes():
    entries = rb.parse_policies("none, llm:design_point ,ppo=models/ppo.zip")
    assert [e.label for e in entries] == ["none", "llm:design_point", "ppo"]
    assert [e.passive for e in entries] == [True, True, False]
    assert entries[2].spec == "models/ppo.zip"
    with pytest.raises(ValueError, match="unique"):
        rb.parse_policies("llm,llm")
    with pytest.raises(ValueError, match="LABEL=SPEC"):
        rb.parse_policies("=llm")


def test_a_seeds_study_is_one_policy_a_seed_drawn_as_one_band(tmp_path):
    for seed in (2, 0, 10):
        run = tmp_path / "rate" / f"seed_{seed}" / "ppo" / "TetherReelRateRandom-v1_1"
        run.mkdir(parents=True)
        (run / "best_model.zip").write_bytes(b"")
    entries = rb.parse_policies(f"llm,rate={tmp_path / 'rate'}")
    assert [e.label for e in entries] == ["llm", "rate/seed_0", "rate/seed_2", "rate/seed_10"]
    assert entries[3].spec.endswith("seed_10/ppo/TetherReelRateRandom-v1_1/best_model.zip")
    assert rb.policy_groups(entries) == {"llm": [0], "rate": [1, 2, 3]}
    episodes = [[{"metrics": {k: float(p + v) for k in rb.METRICS}} for v in (1.0, 2.0)] for p in range(4)]
    path = tmp_path / "axis.png"
    rb.plot_axis(rb.AXES[0], [400.0, 600.0], entries, episodes, path)
    assert path.read_bytes()[:8] == PNG_MAGIC


def test_axes_span_past_the_training_ranges():
    for axis in rb.AXES:
        values = axis.values(8)
        assert len(values) == 8 and values[0] == axis.low and values[-1] == pytest.approx(axis.high)
        assert axis.low < axis.training[0] < axis.design < axis.training[1] < axis.high
        for value in values:
            s = axis.scenario(value)
            changed = {k for k in rb.CONDITIONS if getattr(s, k) != getattr(te.Scenario(), k)}
            assert changed <= {"tether_stiffness_lbf" if axis.name == "stiffness_factor" else axis.name}
    stiff = next(a for a in rb.AXES if a.name == "stiffness_factor")
    assert stiff.scenario(4.0).tether_stiffness_lbf == 250_000.0


def test_summary_counts_failed_episodes_as_diverged_J():
    good = {"metrics": {"objective_J": 0.5, **dict.fromkeys(rb.PROFILE_METRICS, 1.0)}, "diverged": False}
    bad = {"metrics": None, "diverged": True}
    policies = rb.parse_policies("a=llm,b=lrm")
    summary = rb.summarize_set(policies, [[good, good], [good, bad]])
    assert summary["b"]["diverged"] == 1 and summary["a"]["diverged"] == 0
    assert summary["b"]["J"]["worst"] == DIVERGED_J
    assert summary["b"]["J"]["mean"] == pytest.approx((0.5 + DIVERGED_J) / 2)
    assert summary["a"]["win_rate"] == {"b": 0.5} and summary["b"]["win_rate"] == {"a": 0.0}
    assert summary["a"]["J"]["mean_ci95"] == [0.5, 0.5]  # no spread, no interval
    assert summary["b"]["max_tension_lbf"]["mean"] == 1.0  # over the finished episodes
    row = rb.episode_row(bad)
    assert row["objective_J"] == DIVERGED_J and row["max_tension_lbf"] is None and row["diverged"] == 1


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("robustness")
    argv = ["--policies", POLICIES, "--points", "2", "--first", "3", "--n-beads", "10", "--jobs", "1",
            "--out", str(out)]
    assert rb.main(argv) == 0
    return out


def test_cli_writes_every_file(tiny_run):
    names = {"axes.csv", "scenarios.csv", "design_point.csv", "scenarios_J.png", "summary.md", "summary.json",
             *(f"axis_{a.name}.png" for a in rb.AXES)}
    assert names <= {p.name for p in tiny_run.iterdir()}
    for name in names:
        if name.endswith(".png"):
            data = (tiny_run / name).read_bytes()
            assert data.startswith(PNG_MAGIC) and len(data) > 10_000


def test_csv_row_counts_and_columns(tiny_run):
    axes = read_csv(tiny_run / "axes.csv")
    held = read_csv(tiny_run / "scenarios.csv")
    assert len(axes) == 3 * 4 * 2 and len(held) == 3 * 3
    for key in ("policy", "axis", "value", *rb.METRICS, "diverged"):
        assert key in axes[0]
    for key in ("policy", "scenario", *rb.CONDITIONS, *rb.METRICS, "diverged"):
        assert key in held[0]
    assert [r["policy"] for r in held] == [p for p in POLICIES.split(",") for _ in range(3)]
    assert {r["axis"] for r in axes} == {a.name for a in rb.AXES}
    # every policy flies the same scenarios
    by_policy = {}
    for r in held:
        by_policy.setdefault(r["policy"], []).append(tuple(r[k] for k in rb.CONDITIONS))
    assert len(set(map(tuple, by_policy.values()))) == 1


def test_summary_win_rates_and_table(tiny_run):
    summary = json.loads((tiny_run / "summary.json").read_text())
    assert summary["n_scenarios"] == 3 and summary["scenarios"] == "validation" and summary["n_beads"] == 10
    assert list(summary["policies"]) == POLICIES.split(",")
    for label, s in summary["policies"].items():
        assert s["mode"] == "passive law" and s["episodes"] == 3
        assert set(s["win_rate"]) == set(POLICIES.split(",")) - {label}
        assert all(0.0 <= w <= 1.0 for w in s["win_rate"].values())
        j = s["J"]
        assert j["mean"] <= j["worst"] and j["median"] <= j["worst"]
        assert j["mean_ci95"][0] <= j["mean"] <= j["mean_ci95"][1]
    table = (tiny_run / "summary.md").read_text()
    assert "| `taper:design_point` |" in table and "win vs none" in table


def test_same_metrics_as_simulate(tiny_run):
    held = [r for r in read_csv(tiny_run / "scenarios.csv") if r["policy"] == "llm:design_point"]
    law = law_from_spec("llm:design_point")
    for i, row in enumerate(held[:2]):
        scenario = load_set("validation", 10)[i]
        assert float(row["drop_speed_fps"]) == scenario.drop_speed_fps
        metrics = te.simulate(law, scenario).metrics
        for key in rb.METRICS:
            assert float(row[key]) == pytest.approx(metrics[key], rel=1e-9, abs=1e-12), key
    axes = [r for r in read_csv(tiny_run / "axes.csv") if r["policy"] == "none" and r["axis"] == "drag_ratio"]
    metrics = te.simulate("none", te.Scenario(n_beads=10, drag_ratio=float(axes[-1]["value"]))).metrics
    assert float(axes[-1]["value"]) == 6.0
    assert float(axes[-1]["objective_J"]) == pytest.approx(metrics["objective_J"], rel=1e-9)


def test_design_point_and_its_neighbourhood(tiny_run):
    rows = read_csv(tiny_run / "design_point.csv")
    near = rb.neighbourhood()
    assert len(near) == len(rb.CONDITIONS) * len(rb.NEIGHBOURHOOD_STEPS) == 24
    assert len(rows) == 3 * (1 + len(near))
    llm = [r for r in rows if r["policy"] == "llm:design_point"]
    assert llm[0]["condition"] == "" and llm[0]["step"] == ""
    law = law_from_spec("llm:design_point")
    for row, scenario in ((llm[0], te.Scenario(n_beads=10)), (llm[1], near[0][2].replace(n_beads=10))):
        assert float(row["objective_J"]) == pytest.approx(te.simulate(law, scenario).metrics["objective_J"], rel=1e-9)
    assert llm[1]["condition"] == "drop_speed_fps" and float(llm[1]["step"]) == -0.10
    assert float(llm[1]["drop_speed_fps"]) == pytest.approx(450.0)
    summary = json.loads((tiny_run / "summary.json").read_text())["design_point"]
    entry = summary["policies"]["llm:design_point"]
    assert entry["J"] == float(llm[0]["objective_J"])
    assert entry["neighbourhood"]["worst"] == max(float(r["objective_J"]) for r in llm[1:])
    assert "| `llm:design_point` |" in (tiny_run / "summary.md").read_text().split("Design point")[1]


def test_pool_gives_the_same_results_in_order():
    policies = rb.parse_policies("none,llm:design_point")
    cases = [a.scenario(a.low, te.Scenario(n_beads=10)) for a in rb.AXES] + load_set("validation", 10)[:2]
    serial = rb.fly_all(policies, cases, n_beads=10, jobs=1, chunk_size=2)
    pooled = rb.fly_all(policies, cases, n_beads=10, jobs=2, chunk_size=2)
    assert [[e["metrics"] for e in eps] for eps in serial] == [[e["metrics"] for e in eps] for eps in pooled]
    assert [e["scenario"]["drop_speed_fps"] for e in pooled[1]] == [s.drop_speed_fps for s in cases]
    assert not any(math.isnan(e["metrics"]["objective_J"]) for eps in pooled for e in eps)


@pytest.mark.slow
def test_a_ray_instance_gives_the_pool_s_results_in_order():
    """The Ray path (``--ray local``), where Ray is installed (the ``ray`` extra)."""
    pytest.importorskip("ray")
    policies = rb.parse_policies("none,llm:design_point")
    cases = load_set("validation", 10)[:3]
    pooled = rb.fly_all(policies, cases, n_beads=10, jobs=1, chunk_size=2)
    on_ray = rb.fly_all(policies, cases, n_beads=10, jobs=2, chunk_size=2, address="local")
    assert [[e["metrics"] for e in eps] for eps in on_ray] == [[e["metrics"] for e in eps] for eps in pooled]

"""The report: its figures from a score matrix, its checks of the oracle's file, and one tiny run end to end."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rliable")

import agents.report as report
from agents.scenarios import scenario_set
from agents.trained import model_files


def test_figures_of_a_score_matrix():
    scores = np.array([[1.0, 2.0, 4.0], [3.0, 2.0, 1.0]])  # two seeds, three scenarios
    laws = {"a": np.array([2.0, 2.0, 2.0]), "b": np.array([0.5, 3.0, 5.0])}
    oracle = np.array([1.0, 4.0])  # covers the first two scenarios
    conditions = {"drop_speed_fps": np.array([400.0, 500.0, 600.0])}
    out = report.policy_figures(scores, {"J_load": scores}, laws, oracle, conditions, ["s0", "s1"])
    assert out["objective_J"]["mean"]["value"] == pytest.approx(13 / 6)
    assert out["per_seed_J_mean"] == pytest.approx([7 / 3, 2.0]) and out["worst_seed_J_mean"] == pytest.approx(7 / 3)
    assert out["win_rate"] == {"a": pytest.approx(2 / 6), "b": pytest.approx(4 / 6)}
    assert out["win_rate_best_fixed"] == pytest.approx(1 / 6)  # best fixed: 0.5, 2, 2
    only_a = report.policy_figures(scores, {"J_load": scores}, laws, None, conditions, ["s0", "s1"], best_of=["a"])
    assert only_a["win_rate_best_fixed"] == pytest.approx(2 / 6) and only_a["win_rate"] == out["win_rate"]
    ratio = np.array([1.0, 0.5, 3.0, 0.5])
    assert out["regret"]["ratio"]["mean"] == pytest.approx(ratio.mean())
    assert out["regret"]["ratio"]["worst"] == pytest.approx(3.0)
    assert out["regret"]["beats_oracle"] == pytest.approx(2 / 4)
    assert out["regret"]["J_mean_on_oracle_scenarios"] == pytest.approx(2.0)


def test_an_oracle_made_on_other_scenarios_is_refused():
    scenarios = [{"drop_speed_fps": 500.0, "mass_ratio": 0.01, "drag_ratio": 2.0, "tether_stiffness_lbf": 62_500.0}]
    oracle = {"scenarios": [{"scenario": {**scenarios[0], "drop_speed_fps": 501.0}, "oracle_J": 0.1}]}
    with pytest.raises(ValueError, match="another set"):
        report.oracle_J(oracle, scenarios)
    with pytest.raises(ValueError, match="covers 2"):
        report.oracle_J({"scenarios": oracle["scenarios"] * 2}, scenarios)


def test_a_tiny_report_end_to_end_and_its_flights_are_kept(tmp_path, monkeypatch):
    cases = scenario_set("validation", first=2, n_beads=10)
    oracle = {"command": "made here", "scenarios": [
        {"scenario": {c: getattr(s, c) for c in report.CONDITIONS}, "oracle_J": 0.1} for s in cases]}
    (tmp_path / "oracle.json").write_text(json.dumps(oracle))
    argv = ["--controllers", "residual=models/residual.zip", "--laws", "taper:distribution,llm:design_point",
            "--scenarios", "validation", "--first", "2", "--n-beads", "10", "--jobs", "1",
            "--oracle", str(tmp_path / "oracle.json"), "--out", str(tmp_path / "out")]
    assert report.main(argv) == 0
    out = json.loads((tmp_path / "out" / "report.json").read_text())
    assert out["best_learned"] == "residual" and out["n_scenarios"] == 2
    assert out["oracle"]["J_mean"] == pytest.approx(0.1)
    assert {t["target"].split()[0] for t in out["targets"]} == {"mean", "upper", "wins", "J"}
    assert set(out["policies"]) == {"residual", "taper:distribution", "llm:design_point", "taper:scheduled"}
    assert out["policies"]["taper:scheduled"]["kind"] == "privileged law"
    assert "taper:scheduled" in out["policies"]["residual"]["win_rate"]
    assert "taper:scheduled" in out["against_laws"]["residual"]
    for name in ("report.md", "performance_profile.png", "regret.png"):
        assert (tmp_path / "out" / name).is_file()

    def no_flight(entries, *args, **kwargs):
        assert not entries, "every flight was on file"
        return []

    monkeypatch.setattr(report, "fly_all", no_flight)
    assert report.main(argv) == 0
    assert json.loads((tmp_path / "out" / "report.json").read_text())["policies"] == out["policies"]
    with pytest.raises(SystemExit):
        report.main([*argv, "--controllers", "x=no/such/model.zip"])


def test_a_controller_is_a_pattern_of_models_or_a_seeds_study(tmp_path):
    for name, best in (("a", 0.3), ("b", 0.5)):
        (tmp_path / f"m_{name}.zip").write_bytes(b"")
        evaluations = [{"objective_J_mean": best + 1.0}, {"objective_J_mean": best}]
        (tmp_path / f"m_{name}.evaluations.json").write_text(json.dumps({"evaluations": evaluations}))
    c = report.load_controller("m", tmp_path / "m_*.zip")
    assert c.seeds == ("m_a", "m_b") and c.validation_J == pytest.approx(0.4)
    run = tmp_path / "study" / "seed_3" / "ppo" / "X_1"
    run.mkdir(parents=True)
    (run / "best_model.zip").write_bytes(b"")
    c = report.load_controller("s", tmp_path / "study")
    assert c.seeds == ("seed_3",) and c.validation_J is None  # no evaluations: it cannot be ranked
    for missing in (tmp_path / "none_*.zip", tmp_path / "nowhere"):
        with pytest.raises(ValueError, match="controller x"):
            report.load_controller("x", missing)


def test_a_slewed_controller_is_ranked_on_its_validation_scenarios_flown_with_the_limit():
    c = report.load_controller("wide", "slew:2:models/residual.zip")
    assert c.models == ("slew:2:models/residual.zip",)
    # a limit wider than the action range flies the model as it is, on its training's validation scenarios
    model = Path("models/residual.zip")
    assert c.validation_J == report.slewed_validation_J(str(model), model)
    # its kept evaluation's J, to the last bit on both CPUs tried, AVX2 and AVX-512 (see the test below)
    assert c.validation_J == report.kept_validation_J(model)
    assert report._digest("slew:2:models/residual.zip") == report._digest("models/residual.zip")


def test_a_model_s_digest_covers_its_configuration_and_statistics_as_well_as_its_weights(tmp_path):
    """A new statistics or configuration file beside an unchanged ``.zip`` flies again."""
    for suffix in (".zip", ".config.json", ".vecnormalize.pkl"):
        shutil.copy(f"models/residual{suffix}", tmp_path / f"residual{suffix}")
    model = tmp_path / "residual.zip"
    assert [p.name for p in model_files(model).paths()] == ["residual.zip", "residual.config.json",
                                                             "residual.vecnormalize.pkl"]
    seen = {report._digest(str(model))}
    for suffix in (".vecnormalize.pkl", ".config.json"):
        with (tmp_path / f"residual{suffix}").open("ab") as f:
            f.write(b" ")
        seen.add(report._digest(str(model)))
    (tmp_path / "residual.vecnormalize.pkl").unlink()  # flown without statistics: another flight again
    seen.add(report._digest(str(model)))
    assert len(seen) == 4


@pytest.mark.parametrize("name", ["residual_scheduled", "residual_scheduled_slew_loop"])
def test_a_model_on_the_schedule_repeats_its_kept_evaluation_to_the_last_bit(name):
    """The schedule's R1 is added up in a fixed order, so a residual on it flies its kept evaluation's bits.

    With the dot product left to OpenBLAS, both came back 5e-13 off on this AVX-512 CPU.
    """
    model = Path(f"models/{name}.zip")
    assert report.slewed_validation_J(str(model), model) == report.kept_validation_J(model)


def test_the_intervals_are_the_same_for_the_same_scores():
    from agents.seeds import interval_estimates

    x = np.random.default_rng(1).lognormal(size=(3, 40))
    before = np.random.get_state()[1].copy()  # noqa: NPY002  (the generator rliable draws from)
    assert interval_estimates(x) == interval_estimates(x)
    assert interval_estimates(x) != interval_estimates(x, seed=1)
    assert np.array_equal(np.random.get_state()[1], before)  # noqa: NPY002  (left as it was)


def test_a_controller_beats_a_law_only_with_its_whole_interval_below():
    def policy(kind, mean, iqm, seeds):
        return {"kind": kind, "per_seed_J_mean": seeds,
                "objective_J": {"mean": {"value": mean[0], "low": mean[0], "high": mean[1]},
                                "iqm": {"value": iqm[0], "low": iqm[0], "high": iqm[1]}}}

    policies = {"rate": policy("controller", (1.0, 3.0), (0.1, 0.2), [0.5, 1.0, 4.0]),
                "lrm": policy("fixed law", (2.5, 2.5), (0.25, 0.25), [2.5]),
                "llm": policy("fixed law", (9.0, 9.0), (0.15, 0.15), [9.0])}
    out = report.against_laws({"policies": policies})
    assert set(out) == {"rate"}
    assert out["rate"]["lrm"] == {"mean_below": False, "iqm_below": True, "seeds_below_mean": 2, "n_seeds": 3}
    assert out["rate"]["llm"] == {"mean_below": True, "iqm_below": False, "seeds_below_mean": 3, "n_seeds": 3}


@pytest.mark.parametrize("label", ["lrm_distribution", "taper_scheduled", "residual_seed_0",
                                   "residual_scheduled_slew_seed_3", "residual_scheduled_slew_loop_seed_2",
                                   "rate_seed_0", "force_seed_0"])
def test_the_report_s_flights_on_file_are_what_the_code_flies_now(label):
    """Each kind of policy's design-point flight kept in docs/report/flights, flown again here, to the last bit.

    This checks, without the sealed test set, that the figures on file still come from the
    code as it is. The physics and the schedule flew the same bits on an AVX2 and an AVX-512
    CPU (the atmosphere table is built with the C library's functions, not NumPy's vector
    ones; the schedule's dot product is added up in a fixed order, not by BLAS).
    """
    from agents.robustness import PolicyEntry, fly_all

    record = json.loads((Path("docs/report/flights") / f"{label}.json").read_text())
    key = record["key"]
    (flown,) = fly_all([PolicyEntry(label, key["spec"])], scenario_set("design_point", n_beads=key["n_beads"]),
                       n_beads=key["n_beads"], jobs=1)
    assert report._flight(flown[0]) == record["design_point"]


def test_the_flights_on_file_were_flown_by_the_code_as_it_is():
    """Every flight file's key holds the digest of the code that flies now: none is left from older code."""
    digest = report.package_digest()
    stale = [f.name for f in sorted(Path("docs/report/flights").glob("*.json"))
             if json.loads(f.read_text())["key"]["package"] != digest]
    assert not stale, f"flown by other code; run scripts/make_report.sh: {stale}"


def test_the_digest_covers_the_modules_that_fly_and_not_the_report_or_training():
    names = {path.stem for path in report.flight_modules()}
    assert {"evaluate", "baselines", "scenarios", "slew", "trained"} <= names
    assert not names & {"report", "robustness", "seeds", "train", "oracle"}
    assert {path.stem for path in report.flight_modules("robustness")} >= names | {"robustness", "pool"}

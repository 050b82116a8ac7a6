"""The per-scenario oracle: fixed laws redesigned and a profile brake searched by CMA-ES, on a tiny budget."""

import json

import numpy as np
import pytest

pytest.importorskip("cma")

import tether_env as te
from agents.oracle import from_profile, main, to_profile
from tether_env.laws import PROFILE_KNOTS, ProfileBrake


def test_the_box_scaling_goes_both_ways():
    x = np.linspace(0.0, 1.0, 2 * PROFILE_KNOTS)
    np.testing.assert_allclose(from_profile(to_profile(x)), x, atol=1e-12)
    assert isinstance(to_profile(x + 5.0), ProfileBrake)  # clipped into the box


@pytest.mark.slow
def test_the_oracle_is_the_best_of_what_it_found_and_its_profile_flies_again(tmp_path):
    assert main(["--scenarios", "validation", "--first", "2", "--evals", "10", "--design-evals", "5",
                 "--n-beads", "10", "--jobs", "2", "--out", str(tmp_path)]) == 0
    record = json.loads((tmp_path / "oracle.json").read_text())
    assert len(record["scenarios"]) == 2 and (tmp_path / "oracle.md").is_file()
    for row in record["scenarios"]:
        found = [row["laws"][k]["objective_J"] for k in ("llm", "lrm", "taper")] + [row["profile"]["objective_J"]]
        assert row["oracle_J"] == min(found)
        assert 10 <= row["profile"]["evaluations"] <= 10 + 20  # the budget, in whole CMA-ES generations
    from agents.scenarios import scenario_set

    first = scenario_set("validation", first=1, n_beads=10)[0]
    profile = record["scenarios"][0]["profile"]
    law = ProfileBrake(force_knots_lbf=tuple(profile["force_knots_lbf"]),
                       rate_knots_fps=tuple(profile["rate_knots_fps"]))
    assert te.simulate(law, first).metrics["objective_J"] == pytest.approx(profile["objective_J"], rel=1e-12)


def test_a_cut_off_run_resumes_with_the_scenarios_it_finished(tmp_path, monkeypatch):
    import agents.oracle as oracle

    flown: list[int] = []

    def fake(scenario, evals, design_evals, seed):
        flown.append(seed)
        if seed == 2 and len(flown) == 3:
            raise KeyboardInterrupt  # the run is cut off on its third scenario
        laws = {k: {"objective_J": 1.0} for k in ("llm", "lrm", "taper")}
        return {"oracle_J": float(seed), "seed": seed, "laws": laws, "profile": None, "oracle": "llm", "evaluations": 0}

    monkeypatch.setattr(oracle, "oracle_scenario", fake)
    argv = ["--scenarios", "validation", "--first", "4", "--n-beads", "10", "--jobs", "1", "--out", str(tmp_path)]
    with pytest.raises(KeyboardInterrupt):
        main(argv)
    assert not (tmp_path / "oracle.json").exists()
    assert len((tmp_path / "oracle.partial.jsonl").read_text().splitlines()) == 2
    assert main(argv) == 0
    assert flown == [0, 1, 2, 2, 3]  # the two finished scenarios are not flown again
    record = json.loads((tmp_path / "oracle.json").read_text())
    assert [row["seed"] for row in record["scenarios"]] == [0, 1, 2, 3] and record["resumed_scenarios"] == 2
    assert not (tmp_path / "oracle.partial.jsonl").exists()
    (tmp_path / "oracle.partial.jsonl").write_text(json.dumps({"index": 0, "settings": {"evals": 1}, "row": {}}) + "\n")
    with pytest.raises(ValueError, match="other --out"):
        main(argv)

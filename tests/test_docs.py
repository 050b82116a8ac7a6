"""The README and the docs site: size, set-up commands shared with CI, the env page's one copy."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def test_readme_is_at_most_12_kb():
    assert len(README.encode()) <= 12 * 1024


def test_the_readme_set_up_and_test_commands_are_those_ci_runs():
    install = re.search(r"## Install\n\n```bash\n(.*?)```", README, re.S)
    assert install is not None
    commands = [line for line in install.group(1).splitlines() if line.strip()]
    assert len(commands) == 2
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    for command in commands:
        assert command in ci, command
    tests = re.search(r"## Tests and docs\n\n```bash\n(.*?)```", README, re.S)
    assert tests is not None
    assert tests.group(1).splitlines()[0].split("#")[0].strip() in ci


def test_terms_are_defined_where_they_are_first_used():
    for term in ("J", "LRM", "LLM", "design point"):
        assert re.search(rf"\b{term}\b", README).start() == README.find(f"**{term}**") + 2, term


def test_the_env_page_takes_its_text_from_the_docstring_alone():
    page = (ROOT / "docs" / "env.md").read_text()
    assert "<!-- docstring: tether_env.env -->" in page
    assert "## Action Space" not in page  # the tables are the docstring's, not a copy


def test_the_readme_results_are_the_report_s():
    """Each number of the README's results table is the one in docs/report/report.json, as the report wrote it."""
    import json

    report = json.loads((ROOT / "docs" / "report" / "report.json").read_text())
    assert report["scenarios"] == "test" and report["n_scenarios"] == 500
    rows = re.findall(r"^\| `([^`]+)` \| (.+) \|$", README.split("## Results", 1)[1].split("##", 1)[0], re.M)
    assert len(rows) >= 6

    def interval(e):
        return f"{e['value']:.4g}" if e["low"] == e["high"] else f"{e['value']:.4g} ({e['low']:.4g}-{e['high']:.4g})"

    for label, rest in rows:
        p = report["policies"][label]
        cells = [c.strip() for c in rest.split("|")]
        want = [str(len(p["seeds"])), interval(p["objective_J"]["mean"]), interval(p["objective_J"]["iqm"]),
                f"{p['pooled']['median']:.4g}", f"{p['pooled']['worst']:.4g}",
                f"{100 * p['win_rate_best_fixed']:.0f} %"]
        assert cells == want, label


def test_the_readme_oracle_figures_are_the_oracle_s_and_the_report_s():
    """The README's mean J of the oracle and of taper:distribution on its scenarios, as their commands wrote them."""
    import json

    oracle = json.loads((ROOT / "docs" / "oracle" / "oracle.json").read_text())
    report = json.loads((ROOT / "docs" / "report" / "report.json").read_text())
    mean_oracle = sum(r["oracle_J"] for r in oracle["scenarios"]) / len(oracle["scenarios"])
    taper = report["policies"]["taper:distribution"]["regret"]["J_mean_on_oracle_scenarios"]
    match = re.search(r"mean J (\d\.\d+) on those (\d+), against (\d\.\d+) for\s+`taper:distribution`", README)
    assert match is not None
    assert (match.group(1), int(match.group(2)), match.group(3)) == (f"{mean_oracle:.3f}", len(oracle["scenarios"]),
                                                                      f"{taper:.3f}")

"""The command a result file records: quoted so that the shell runs it again as it was given."""

import shlex
import sys

from tether_env.provenance import command_line


def test_the_command_is_quoted_as_the_shell_needs_and_reads_back_to_its_words():
    argv = ["--controllers", "a=runs/x,b=slew:0.02:runs/y", "--laws", "taper:distribution", "--out", "my dir"]
    command = command_line("agents.report", argv)
    assert command.startswith("python -m agents.report --controllers ")
    assert "'my dir'" in command
    assert shlex.split(command) == ["python", "-m", "agents.report", *argv]


def test_without_arguments_the_command_is_this_process_s(monkeypatch):
    monkeypatch.setattr(sys, "argv", ["ignored", "--jobs", "2"])
    assert command_line("agents.seeds") == "python -m agents.seeds --jobs 2"
    assert command_line("agents.seeds", []) == "python -m agents.seeds"

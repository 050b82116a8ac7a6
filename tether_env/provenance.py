"""The command a result file records, so a reader can run it again as it stands."""

from __future__ import annotations

import shlex
import sys
from collections.abc import Sequence


def command_line(module: str, argv: Sequence[str] | None = None) -> str:
    """``python -m MODULE ARGS``, quoted as the shell needs (``argv``: this process's arguments by default)."""
    return shlex.join(["python", "-m", module, *(sys.argv[1:] if argv is None else argv)])

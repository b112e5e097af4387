"""The README's Quick start: exactly two commands, the first runs a built-in scenario,
the second is what CI runs."""

import re
import shlex
from pathlib import Path

from turgor.config import builtin_scenarios

ROOT = Path(__file__).parents[1]


def quick_start() -> list[str]:
    text = (ROOT / "README.md").read_text()
    section = text.split("## Quick start", 1)[1]
    block = re.search(r"```\n(.*?)```", section, re.S).group(1)
    return [line for line in block.splitlines() if line.strip()]


def test_quick_start_has_two_commands_the_first_runs_a_builtin_scenario():
    first, second = quick_start()
    words = shlex.split(first.split("turgor run", 1)[1])
    assert words[0] in builtin_scenarios()
    assert "--out" in words


def test_the_second_quick_start_command_is_what_ci_runs():
    second = quick_start()[1]
    assert second in (ROOT / ".ci" / "run").read_text()

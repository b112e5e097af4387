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


# a number with a unit, a share or a multiple: 5 m/s, 150 kPa, 27.4 %, 1.11x, 17 minutes
FIGURE = re.compile(
    r"(?<![\w.])\d[\d,]*(?:\.\d+)?(?:e-?\d+)?\s?"
    r"(?:%|kPa|MPa|mN|N/m|us|ns|ms|s|min|minutes|h|hours|m/s|um|mm|GB|MB|kB|x)(?![\w/])"
)


def prose(text: str) -> str:
    """``text`` without its fenced code blocks (commands and their inputs)."""
    return re.sub(r"```.*?```", "", text, flags=re.S)


def test_every_figure_in_the_readme_prose_is_in_a_generated_doc():
    """The README quotes no number that docs/ does not hold (the generated tables of
    validation.md, performance.md and the paper's report, or a parameter of model.md):
    measured figures live in the docs, each with its date and command."""
    docs = "\n".join(p.read_text() for p in (ROOT / "docs").rglob("*.md") if p.name != "history.md")
    figures = FIGURE.findall(prose((ROOT / "README.md").read_text()))
    assert figures  # the pattern finds the README's figures (5 m/s, 150 kPa, ...)
    missing = sorted({f for f in figures if f not in docs})
    assert not missing, f"in the README but in no doc: {missing}"


def test_the_readme_and_docs_name_nothing_outside_the_repository():
    """A clone has no ../shared folder nor issue tracker: nothing may point there."""
    for p in [ROOT / "README.md", *(ROOT / "docs").rglob("*.md")]:
        text = p.read_text()
        assert "../shared" not in text and "MODEL.md" not in text, p
        assert not re.search(r"\bissue \d+", text, re.I), p


def test_the_times_the_cli_quotes_are_the_table_of_docs_performance():
    """`turgor scenarios` and `turgor figure list` quote turgor/durations.py; the table
    "How long what takes" in docs/performance.md gives the same time for every built-in
    scenario and figure set."""
    from turgor.durations import FIGURES, SCENARIOS
    from turgor.experiments.registry import FIGURES as SETS

    assert set(SCENARIOS) == set(builtin_scenarios()) and set(FIGURES) == set(SETS)
    text = (ROOT / "docs" / "performance.md").read_text()
    for name, took in {**SCENARIOS, **FIGURES}.items():
        assert took, f"{name}: no time"
        row = rf"^\| `{re.escape(name)}` \| [^|]+ \| {re.escape(took)} \|"
        assert re.search(row, text, re.M), f"{name}: {took} not in docs/performance.md"

import pytest

from turgor.config import scenario_from_dict


@pytest.fixture
def scenario():
    """Build a scenario from nested overrides (validated like a TOML file)."""

    def make(**sections):
        return scenario_from_dict(sections)

    return make

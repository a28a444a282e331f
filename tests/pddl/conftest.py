from pathlib import Path

import pytest

from services.pddl import Domain, load_domain

DATA = Path(__file__).parent / "data"

CORPUS = {
    "blocks": "blocks-problem.pddl",
    "fetch": "fetch-problem.pddl",
    "household": "household-problem.pddl",
    "lamps": "lamps-problem.pddl",
}


@pytest.fixture(scope="session")
def domains() -> dict[str, Domain]:
    return {name: load_domain(DATA / f"{name}-domain.pddl") for name in CORPUS}

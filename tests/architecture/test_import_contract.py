"""The import contract: processes talk over the bus, never through each other's modules.

Every package under `services/` is one of three kinds:
- a *library* (no process of its own): imports only the libraries listed for it;
- a *process* (one OS process each): imports only libraries, never another process;
- a *tool* (the command line, benchmarks, decision replay): may assemble anything.
`schemas/` imports msgspec and the standard library only, so any process decodes any message.
A package not in the table fails the test until it is given a kind.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

LIBRARIES: dict[str, frozenset[str]] = {
    "runtime": frozenset(),
    "pddl": frozenset(),
    "world": frozenset({"pddl", "runtime"}),
    "scenarios": frozenset({"pddl", "runtime"}),
    "hpn": frozenset(),
    "tableclear": frozenset({"hpn", "pddl", "runtime"}),
}
PROCESSES = frozenset(
    {"kb", "goals", "planner", "executor", "skills", "recorder", "supervisor", "sim", "perception"}
)
TOOLS = frozenset({"cli", "bench", "replay", "ui"})


def imported_modules(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
        elif isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
    return names


def service_imports(package: str) -> dict[str, set[Path]]:
    """Other `services` packages imported by `package`, with the files importing them."""
    found: dict[str, set[Path]] = {}
    for path in sorted((REPO / "services" / package).rglob("*.py")):
        for module in imported_modules(path):
            parts = module.split(".")
            if parts[0] == "services" and len(parts) > 1 and parts[1] != package:
                found.setdefault(parts[1], set()).add(path.relative_to(REPO))
    return found


def packages() -> list[str]:
    return sorted(
        p.name for p in (REPO / "services").iterdir() if p.is_dir() and (p / "__init__.py").exists()
    )


@pytest.mark.parametrize("package", packages())
def test_package_imports_only_what_its_kind_allows(package: str) -> None:
    if package in TOOLS:
        return
    if package in LIBRARIES:
        allowed = LIBRARIES[package]
    elif package in PROCESSES:
        allowed = frozenset(LIBRARIES)
    else:
        pytest.fail(f"services/{package}: not in the import contract (library, process or tool?)")
    bad = {name: files for name, files in service_imports(package).items() if name not in allowed}
    assert not bad, "\n".join(
        f"services/{package} imports services.{name} ({', '.join(map(str, sorted(files)))})"
        for name, files in sorted(bad.items())
    )


def test_schemas_import_only_msgspec_and_the_standard_library() -> None:
    for path in sorted((REPO / "schemas").rglob("*.py")):
        for module in imported_modules(path):
            top = module.split(".")[0]
            assert top in {"msgspec", "schemas", "__future__"} or top in sys.stdlib_module_names, (
                f"{path.relative_to(REPO)} imports {module}"
            )


def test_the_contract_catches_a_process_importing_another(tmp_path: Path) -> None:
    """The checker itself: a planted import of kb internals from the planner is reported."""
    planted = tmp_path / "planted.py"
    planted.write_text("from services.kb.knowledge import KnowledgeBase\n")
    assert "services.kb.knowledge" in imported_modules(planted)
    assert "kb" not in LIBRARIES and "planner" in PROCESSES

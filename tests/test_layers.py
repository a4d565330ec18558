"""The import layers of ``[tool.importlinter]`` in pyproject.toml hold, with no import cycle.

import-linter reads every import statement, function-level ones included, so a
lazy import against the layer order breaks the contract as a top-level one does.
"""

import pkgutil
import tomllib
from pathlib import Path

import railstab

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"


def _contracts() -> dict:
    config = tomllib.loads(PYPROJECT.read_text(encoding="utf-8"))["tool"]["importlinter"]
    return {contract["id"]: contract for contract in config["contracts"]}


def test_the_import_contracts_are_kept():
    from importlinter.cli import lint_imports

    assert lint_imports(config_filename=str(PYPROJECT), no_cache=True, no_logo=True) == 0


def test_every_module_of_the_package_has_a_layer():
    # a module left out of the layers would be free to import anything
    layered = {name.strip() for layer in _contracts()["layers"]["layers"] for name in layer.split("|")}
    modules = {module.name for module in pkgutil.iter_modules(railstab.__path__)}
    assert modules - layered == set()

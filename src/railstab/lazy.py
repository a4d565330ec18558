"""Package attributes imported on first use (PEP 562 module ``__getattr__``).

``import railstab.linear`` (and every ``railstab`` command that needs one constant
of it) should not pay for scipy, numba and matplotlib when the command does not
use them, so the package ``__init__`` modules name their public attributes and
the submodule each lives in, and import that submodule only when the attribute
is first read.
"""

from __future__ import annotations

import importlib


def lazy_attributes(package: str, homes: dict[str, str]):
    """``(__getattr__, __dir__)`` for a package whose attribute ``name`` lives in ``homes[name]``.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    homes : dict of {attribute: submodule}
        Dotted submodule names relative to the package; an attribute named like
        the last part of its submodule is the submodule itself.
    """

    def __getattr__(name: str):
        if name not in homes:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module = importlib.import_module(f"{package}.{homes[name]}")
        return module if homes[name].rsplit(".", 1)[-1] == name else getattr(module, name)

    def __dir__():
        return sorted(set(homes) | set(vars(importlib.import_module(package))))

    return __getattr__, __dir__


def homes_of(modules: dict[str, str]) -> dict[str, str]:
    """``{attribute: submodule}`` from ``{submodule: "name1 name2 ..."}`` (a readable table)."""
    return {name: module for module, names in modules.items() for name in names.split()}

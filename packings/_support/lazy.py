"""Lazy package namespaces: a public name imports its submodule on first use (PEP 562).

``import packings`` (or ``transfer``, ``theory``) then costs almost nothing, and a
command pays only for what it uses; ``from packings import generate_packing``
still works as always.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import ClassVar

__all__ = ["attach"]


class _LazyPackage(types.ModuleType):
    """A package module whose exported names are never shadowed by its submodules.

    Importing ``transfer.free_modes`` makes Python set the attribute
    ``free_modes`` of ``transfer`` to the submodule; where a public function has
    the submodule's name, the function must stay what ``transfer.free_modes``
    means (the submodule is still in ``sys.modules``).
    """

    _exports: ClassVar[dict[str, str]] = {}

    def __setattr__(self, name, value):
        if (
            isinstance(value, types.ModuleType)
            and name in self._exports
            and value.__name__ == f"{self.__name__}.{name}"
        ):
            return
        super().__setattr__(name, value)


def attach(package: str, exports: dict[str, str]):
    """``__getattr__``, ``__dir__`` and ``__all__`` for a package's lazy namespace.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    exports : dict of str to str
        Public name -> the submodule (relative to the package) that defines it.

    Returns
    -------
    (callable, callable, list of str)
    """
    module = sys.modules[package]
    module.__class__ = _LazyPackage
    object.__setattr__(module, "_exports", dict(exports))

    def __getattr__(name: str):
        try:
            where = exports[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        value = getattr(importlib.import_module(f"{package}.{where}"), name)
        module.__dict__[name] = value  # the next access is a plain attribute
        return value

    def __dir__() -> list[str]:
        return sorted(set(module.__dict__) | set(exports))

    return __getattr__, __dir__, sorted(exports)

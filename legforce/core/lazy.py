"""Package faces that load on first use.

A package's ``__init__`` names its public API (``__all__``) and where each name lives; the
module behind a name is imported when the name is first asked for (PEP 562), not when the
package is. So ``legforce.forces.methods`` (a tuple of names the CLI needs to build its
parser) does not import the QP back ends, and ``import legforce`` does not import Pinocchio:
the CLI loads what the command it runs needs, no more.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable


def lazy_exports(
    package: str, exports: dict[str, str]
) -> tuple[Callable[[str], object], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package`` whose public names are ``exports``: name ->
    the module that defines it (absolute dotted path). A name is imported once, then kept in
    the package's namespace."""
    namespace = importlib.import_module(package).__dict__

    def __getattr__(name: str) -> object:  # noqa: N807 (the module protocol's name)
        try:
            module = exports[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:  # noqa: N807
        return sorted(set(namespace) | set(exports))

    return __getattr__, __dir__

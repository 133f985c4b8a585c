"""A griffe extension for the API reference (mkdocs.yml: mkdocstrings' ``extensions``).

planview._core is a compiled module; griffe reads its stub, python/planview/_core.pyi, instead. The
stub declares the vectorized functions (``wrap_angle``, ``render``, ``Camera.plan_position``, ...)
only as ``@overload`` variants, with the docstring on the first one. Griffe attaches overloads to an
implementation, and a stub has none, so these functions would be missing from the reference. This
extension turns each such group into one function: the signature and docstring of its first
documented variant, the variants as its overloads.
"""

from __future__ import annotations

from typing import Any

import griffe


class StubOverloads(griffe.Extension):
    """Functions declared only by overloads become documented functions."""

    def on_module_members(self, *, mod: griffe.Module, **kwargs: Any) -> None:
        _adopt_overloads(mod)

    def on_class_members(self, *, cls: griffe.Class, **kwargs: Any) -> None:
        _adopt_overloads(cls)


def _adopt_overloads(parent: griffe.Module | griffe.Class) -> None:
    for name, variants in list(parent.overloads.items()):
        if not variants or name in parent.members:
            continue
        documented = next((f for f in variants if f.docstring), variants[0])
        function = griffe.Function(
            name,
            lineno=documented.lineno,
            endlineno=documented.endlineno,
            parameters=documented.parameters,
            returns=documented.returns,
            docstring=documented.docstring,
            parent=parent,
        )
        function.overloads = variants
        parent.set_member(name, function)
        del parent.overloads[name]

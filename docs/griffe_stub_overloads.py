"""A griffe extension for the API reference (mkdocs.yml: mkdocstrings' ``extensions``).

planview._core is a compiled module; griffe reads its stub, python/planview/_core.pyi, instead. The
stub declares the vectorized functions (``wrap_angle``, ``render``, ``Camera.plan_position``, ...)
only as ``@overload`` variants, with the docstring on the first one. Griffe attaches overloads to an
implementation, and a stub has none, so these functions would be missing from the reference. This
extension turns each such group into one function: the docstring of its first documented variant,
a signature that every variant fits (each parameter positional when any variant takes it so, with
the first default any variant gives it), and the variants as its overloads.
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
            parameters=_common_parameters(variants),
            docstring=documented.docstring,
            parent=parent,
        )
        function.overloads = variants
        parent.set_member(name, function)
        del parent.overloads[name]


def _common_parameters(variants: list[griffe.Function]) -> griffe.Parameters:
    """The parameters of the longest variant, each as general as the variants allow."""
    longest = max(variants, key=lambda f: len(f.parameters))
    parameters = []
    for parameter in longest.parameters:
        forms = [f.parameters[parameter.name] for f in variants if parameter.name in f.parameters]
        kinds = {form.kind for form in forms}
        kind = griffe.ParameterKind.positional_or_keyword
        if kind not in kinds:
            kind = parameter.kind
        default = next((form.default for form in forms if form.default is not None), None)
        parameters.append(griffe.Parameter(parameter.name, kind=kind, default=default))
    return griffe.Parameters(*parameters)

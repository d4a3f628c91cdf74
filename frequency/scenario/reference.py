"""Generate the reference of the scenario language from its pydantic models.

``python -m frequency.scenario.reference > docs/scenario_reference.md`` rewrites the reference;
a test checks that the committed file is up to date, so the documentation cannot drift from the
schema.
"""
from __future__ import annotations

import typing
from typing import Any

import annotated_types
from pydantic import BaseModel
from pydantic.fields import FieldInfo

from frequency import scenario as scn
from frequency.scenario.plausibility import typical_range


def _models_in(ann: Any) -> list[type[BaseModel]]:
    out: list[type[BaseModel]] = []
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        out.append(ann)
    for a in typing.get_args(ann):
        out += _models_in(a)
    return out


def _type_name(ann: Any) -> str:
    models = _models_in(ann)
    if models:
        names = " or ".join(m.__name__ for m in models)
        return f"list of {names}" if typing.get_origin(ann) is list else names
    if typing.get_origin(ann) is typing.Literal:
        return " or ".join(repr(a) for a in typing.get_args(ann))
    s = str(ann).replace("typing.", "").replace("frequency.scenario.", "")
    s = s.replace("frequency.scenario.", "").replace("<class '", "").replace("'>", "")
    return s.replace("|", "or")


def _hard_bounds(f: FieldInfo) -> str:
    """The field's refusal bounds (``> 0``, ``<= 2``, ...) from its pydantic metadata."""
    marks = []
    for m in f.metadata:
        for cls, sym in ((annotated_types.Gt, ">"), (annotated_types.Ge, ">="),
                         (annotated_types.Lt, "<"), (annotated_types.Le, "<=")):
            if isinstance(m, cls):
                marks.append(f"{sym} {getattr(m, cls.__name__.lower()):g}")
    return ", ".join(marks)


def _typical(path: str) -> str:
    """Typical range of a key path, warning outside (:mod:`~frequency.scenario.plausibility`)."""
    rng = typical_range(path)
    return f"{rng.low:g}..{rng.high:g} ({rng.source})" if rng is not None else ""


def reference_markdown() -> str:
    """Markdown tables of every section and field of :class:`frequency.scenario.Scenario`."""
    lines = ["# Scenario reference", "",
             "Generated from the schema by `python -m frequency.scenario.reference`; every value "
             "is SI.",
             ""]
    todo: list[tuple[str, str, type[BaseModel]]] = [("(top level)", "", scn.Scenario)]
    seen: set[type[BaseModel]] = set()
    while todo:
        path, plain, model = todo.pop(0)
        if model in seen:
            continue
        seen.add(model)
        doc = (model.__doc__ or "").strip().splitlines()[0] if model.__doc__ else ""
        lines += [f"## `{path}` — {model.__name__}", "", doc, "",
                  "| key | type | default | refused unless | typical (warning outside) "
                  "| description |", "|---|---|---|---|---|---|"]
        for name, f in model.model_fields.items():
            default = "required" if f.is_required() else repr(
                f.get_default(call_default_factory=True))
            if len(default) > 40:
                default = "(section defaults)"
            key = f"{plain}.{name}" if plain else name
            lines.append(f"| `{name}` | {_type_name(f.annotation)} | {default} | "
                         f"{_hard_bounds(f)} | {_typical(key)} | {f.description or ''} |")
            sub = "" if path == "(top level)" else path + "."
            item = ".*" if typing.get_origin(f.annotation) is list else ""
            for m in _models_in(f.annotation):
                tag = ""
                if "type" in m.model_fields and m.model_fields["type"].annotation is not str:
                    tag = f" (type = {typing.get_args(m.model_fields['type'].annotation)[0]!r})"
                if "kind" in m.model_fields:
                    tag = f" (kind = {typing.get_args(m.model_fields['kind'].annotation)[0]!r})"
                todo.append((f"{sub}{name}{tag}", key + item, m))
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":  # pragma: no cover
    print(reference_markdown())

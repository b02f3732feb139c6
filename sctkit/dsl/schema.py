"""JSON Schema validation of parsed documents, with errors at the position the user wrote.

The schemas in ``schemas/`` are the single source of truth for the shape of every file kind;
this module only runs them (Draft 2020-12) and turns each failure into a :class:`Diagnostic`
with a position and, for unknown keys and enum values, a "did you mean".
"""

from __future__ import annotations

import functools
import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from sctkit.dsl.diagnostics import Diagnostic, did_you_mean
from sctkit.dsl.yaml_loader import Document

FILE_KINDS: dict[str, str] = {
    "class": "an abstract class of the object database",
    "object": "a concrete object of the object database",
    "template": "a Shared Control Template",
    "vocabulary": "the predicate vocabulary",
    "robot": "the robot's frames, sensors and elbow targets",
    "world": "a world state",
    "scenario": "a sequence of tasks for sct run",
    "controller": "the controller's parameters",
    "perception": "the perception parameters: anchoring and odometry",
    "boundaries": "the virtual workspace boundaries around the user and the chair",
    "library": "a library's manifest: the library it extends",
}
"""Every file kind, by the first key of its files."""

SCHEMA_BASE = "https://sctkit.dev/schemas/"


def schemas_dir() -> Path:
    """The folder holding the JSON Schemas (inside the wheel, or the checkout)."""
    from sctkit.dsl.library import bundled_root

    return bundled_root() / "schemas"


@functools.cache
def _schemas() -> tuple[dict[str, Any], Any]:
    """The schemas by name, and the registry that resolves their references."""
    from referencing import Registry, Resource

    resources = []
    raw: dict[str, Any] = {}
    for path in sorted(schemas_dir().glob("*.schema.json")):
        schema = json.loads(path.read_text(encoding="utf-8"))
        raw[path.name.removesuffix(".schema.json")] = schema
        resources.append((schema["$id"], Resource.from_contents(schema)))
    registry: Registry[Any] = Registry().with_resources(resources)
    return raw, registry


def schema_of(kind: str) -> dict[str, Any]:
    """The JSON Schema of a file kind, as written (shared: treat it as read-only)."""
    schema: dict[str, Any] = _schemas()[0][kind]
    return schema


@functools.cache
def _validators() -> dict[str, Any]:
    from jsonschema import Draft202012Validator

    raw, registry = _schemas()
    return {kind: Draft202012Validator(raw[kind], registry=registry) for kind in FILE_KINDS}


def _frozen(value: Any) -> Any:
    """A hashable copy of a parsed value that tells apart every value the schema could."""
    if isinstance(value, dict):
        return (dict, tuple((k, _frozen(v)) for k, v in value.items()))
    if isinstance(value, list):
        return (list, tuple(_frozen(v) for v in value))
    return (type(value), value)


class SchemaMemo:
    """Parts of documents found valid, for a long-lived caller (the editor) that checks the
    same document again and again with one value changed.

    Whether a value is valid against a referenced schema (``$ref``) depends on the value and
    on that schema only (the schemas have no dynamic references): a part found valid before,
    under the same ``$ref``, is valid again and is not descended into. Parts with errors are
    always checked again, so every error is what :func:`validate_document` finds without it.
    """

    LIMIT = 20_000
    """Most parts remembered (then it starts again)."""

    def __init__(self) -> None:
        self._valid: set[tuple[int, Any]] = set()
        self._by_kind: dict[str, Any] = {}

    def validator(self, kind: str) -> Any:
        """The schema validator of a file kind, remembering what it found valid."""
        if kind not in self._by_kind:
            from jsonschema import Draft202012Validator, validators

            plain_ref = Draft202012Validator.VALIDATORS["$ref"]

            def ref(validator: Any, ref: str, instance: Any, schema: Any) -> Iterator[Any]:
                key = (id(schema), _frozen(instance))  # the schemas live as long as the process
                if key in self._valid:
                    return
                errors = list(plain_ref(validator, ref, instance, schema))
                if not errors:
                    if len(self._valid) >= self.LIMIT:
                        self._valid.clear()
                    self._valid.add(key)
                yield from errors

            cls = validators.extend(Draft202012Validator, {"$ref": ref})  # type: ignore[no-untyped-call]
            raw, registry = _schemas()
            self._by_kind[kind] = cls(raw[kind], registry=registry)
        return self._by_kind[kind]


def _type_name(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int | float):
        return "number"
    if isinstance(value, str):
        return f"string '{value}'" if len(value) < 40 else "string"
    if isinstance(value, list):
        return "list"
    return "mapping"


_JSON_TYPES: dict[str, tuple[type, ...]] = {
    "null": (type(None),),
    "boolean": (bool,),
    "integer": (int,),
    "number": (int, float),
    "string": (str,),
    "array": (list,),
    "object": (dict,),
}


def _fits(branch: Any, instance: Any) -> bool:
    """Whether a union's branch takes values of ``instance``'s type (a mapping given where a
    name or a mapping is allowed: the mapping branch is the one the author meant)."""
    if not isinstance(branch, dict):
        return True
    if "enum" in branch or "const" in branch:
        values = branch.get("enum", [branch.get("const")])
        return any(type(v) is type(instance) for v in values)
    kinds = branch.get("type")
    if kinds is None:
        return True
    kinds = [kinds] if isinstance(kinds, str) else kinds
    is_bool = isinstance(instance, bool)
    return any(
        isinstance(instance, _JSON_TYPES.get(k, ())) and (k == "boolean") == is_bool for k in kinds
    )


def _yaml_text(value: Any) -> str:
    """A schema value as YAML writes it (``true``, ``null``, ``'open'``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    return f"'{value}'" if isinstance(value, str) else str(value)


def _python_literal(value: Any) -> str | None:
    """A hint for Python's spellings where YAML has its own (a quoted 'True' is a string)."""
    yaml_word = {"True": "true", "False": "false", "None": "null"}.get(str(value).strip("'\""))
    if isinstance(value, str) and yaml_word:
        return f"YAML writes {yaml_word} (unquoted, lower case) where Python writes {value}"
    return None


def _leaves(error: Any) -> Iterator[Any]:
    """The most specific errors under an ``anyOf``/``oneOf``/``if-then`` failure: those of the
    branch that takes the given value's type, when one does."""
    if error.validator in {"anyOf", "oneOf"} and error.context:
        from jsonschema.exceptions import best_match

        branches = error.validator_value
        fitting = [
            e
            for e in error.context
            if e.schema_path
            and isinstance(e.schema_path[0], int)
            and _fits(_resolved(branches[e.schema_path[0]]), error.instance)
        ]
        chosen = best_match(fitting or error.context)
        # a misspelt key reads better than the required key it stands for ({comand: close})
        unknown = [
            e
            for e in fitting
            if e.validator == "additionalProperties" and e.absolute_path == chosen.absolute_path
        ]
        if chosen.validator == "required" and unknown:
            chosen = unknown[0]
        yield from _leaves(chosen)
    else:
        yield error


def _resolved(branch: Any) -> Any:
    """A branch as written, its ``$ref`` followed (one level)."""
    if isinstance(branch, dict) and "$ref" in branch:
        _, registry = _schemas()
        try:
            return registry.resolver().lookup(branch["$ref"]).contents
        except Exception:  # an unresolvable reference: judge by nothing
            return {}
    return branch


def _diagnose(doc: Document, error: Any) -> Diagnostic:
    path = tuple(error.absolute_path)
    v = error.validator
    if v == "additionalProperties":
        allowed = list(error.schema.get("properties", {}))
        extra = (
            sorted(set(error.instance) - set(allowed)) if isinstance(error.instance, dict) else []
        )
        key = extra[0] if extra else "?"
        return Diagnostic(
            "E-key",
            f"unknown key '{key}'",
            doc.mark((*path, key), key=True),
            did_you_mean(key, allowed),
        )
    if v == "required":
        missing = error.message.split("'")[1] if "'" in error.message else error.message
        return Diagnostic("E-required", f"missing key '{missing}'", doc.mark(path, key=True))
    if v in {"enum", "const"}:
        options = error.validator_value if v == "enum" else [error.validator_value]
        value = error.instance
        hint = _python_literal(value) or did_you_mean(str(value), [str(o) for o in options])
        shown = ", ".join(_yaml_text(o) for o in options)
        what = f"one of {shown}" if len(options) > 1 else shown
        return Diagnostic("E-enum", f"{_type_name(value)} is not {what}", doc.mark(path), hint)
    if v == "type":
        expected = error.validator_value
        exp = " or ".join(expected) if isinstance(expected, list) else expected
        exp = exp.replace("object", "mapping").replace("array", "list")
        return Diagnostic(
            "E-type",
            f"expected {exp}, got {_type_name(error.instance)}",
            doc.mark(path),
            _python_literal(error.instance),
        )
    if v == "pattern":
        desc = error.schema.get("description", "")
        return Diagnostic(
            "E-schema", f"{_type_name(error.instance)} is malformed", doc.mark(path), desc or None
        )
    if v in {"maxLength", "minLength"} and isinstance(error.instance, str):
        n = error.validator_value
        shown = error.instance if len(error.instance) <= 40 else error.instance[:37] + "..."
        what = f"longer than {n}" if v == "maxLength" else f"shorter than {n}"
        return Diagnostic(
            "E-schema",
            f"'{shown}' is {what} characters ({len(error.instance)})",
            doc.mark(path),
        )
    if v == "propertyNames":
        bad = error.instance if isinstance(error.instance, str) else "?"
        shown = bad if len(bad) <= 40 else f"{bad[:37]}... ({len(bad)} characters)"
        return Diagnostic("E-schema", f"'{shown}' is not a valid name", doc.mark(path))
    if v in {"minProperties", "maxProperties"} and isinstance(error.instance, dict):
        keys = list(error.schema.get("properties", {}))
        n = error.validator_value
        given = ", ".join(f"'{k}'" for k in error.instance) or "none"
        what = f"at most {n}" if v == "maxProperties" else f"at least {n}"
        return Diagnostic(
            "E-schema",
            f"expected {what} of the keys {', '.join(keys)}; got {given}",
            doc.mark(path),
            "combine several events with 'all' or 'any'" if "all" in keys else None,
        )
    message = error.message if len(error.message) < 160 else error.message[:157] + "..."
    return Diagnostic("E-schema", message, doc.mark(path))


def validate_document(doc: Document, memo: SchemaMemo | None = None) -> list[Diagnostic]:
    """Check one document against the schema of its kind; all problems, in file order.

    ``memo`` skips the parts found valid in earlier checks (the same problems, found faster).
    """
    kind = doc.kind
    if not isinstance(doc.data, dict) or kind not in FILE_KINDS:
        shown = f"'{kind}'" if kind else "nothing"
        return [
            Diagnostic(
                "E-kind",
                f"the first key must name the file kind, found {shown}",
                doc.mark((kind,), key=True) if kind else doc.mark(),
                did_you_mean(kind, FILE_KINDS) if kind else f"one of: {', '.join(FILE_KINDS)}",
            )
        ]
    validator = memo.validator(kind) if memo is not None else _validators()[kind]
    out: list[Diagnostic] = []
    for error in validator.iter_errors(doc.data):
        path = tuple(error.absolute_path)
        if any(path[: len(r)] == r for r in doc.refused):
            continue  # the loader refused this value (a bad tag) and said so
        for leaf in _leaves(error):
            out.append(_diagnose(doc, leaf))
    return out

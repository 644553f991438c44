"""docs/python.md lists the whole public API, and what it lists has a docstring."""

import re

import polydem
from conftest import SOURCE_DIR

DOC = (SOURCE_DIR / "docs" / "python.md").read_text()
CLASSES = [
    polydem.Run, polydem.Snapshot, polydem.Scene, polydem.Simulation, polydem.Measurement, polydem.World,
    polydem.BenchBed,
]


def documented(name):
    return re.search(r"`(polydem\.|[A-Za-z]+\.)?" + re.escape(name) + r"(\(|`)", DOC) is not None


def public(cls):
    return [n for n in vars(cls) if not n.startswith("_")]


def test_every_public_name_is_documented():
    missing = [n for n in polydem.__all__ + ["__version__"] if not documented(n)]
    for cls in CLASSES:
        missing += [f"{cls.__name__}.{n}" for n in public(cls) if not documented(n)]
    assert not missing


def test_every_function_and_class_has_a_docstring():
    undocumented = [n for n in polydem.__all__ if callable(getattr(polydem, n)) and not getattr(polydem, n).__doc__]
    for cls in CLASSES:
        for n in public(cls):
            member = vars(cls)[n]
            target = member.__func__ if isinstance(member, (classmethod, staticmethod)) else member
            if callable(target) and not getattr(target, "__doc__", None):
                undocumented.append(f"{cls.__name__}.{n}")
    assert not undocumented

"""scripts/footprint.py: a package counts towards the requirement that alone brings it, a package
several bring is shared, and a requirement's extras are followed (trimesh[easy] brings scipy)."""

from __future__ import annotations

import importlib.util
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _script():
    spec = importlib.util.spec_from_file_location("footprint", ROOT / "scripts" / "footprint.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


REQUIRES = {
    "urdfdyn": ["pin>=3", "yourdfpy", 'sympy; extra == "symbolic"',
                'urdfdyn[symbolic]; extra == "test"'],
    "pin": ["numpy", "cmeel-boost"], "yourdfpy": ["numpy", "trimesh[easy]"],
    "trimesh": ["numpy", 'scipy; extra == "easy"', 'embreex; extra == "all"'],
    "sympy": ["mpmath"], "numpy": [], "cmeel-boost": [], "scipy": ["numpy"], "mpmath": [],
    "embreex": [],
}
SIZES = dict.fromkeys(REQUIRES, 1)


def test_closure_follows_the_extras_asked_for_only():
    fp = _script()
    assert fp._closure("yourdfpy", REQUIRES, SIZES) == {"yourdfpy", "numpy", "trimesh", "scipy"}
    assert fp._closure("trimesh", REQUIRES, SIZES) == {"trimesh", "numpy"}
    assert "embreex" in fp._closure("trimesh", REQUIRES, SIZES, ("all",))


def test_groups_name_core_and_extras_and_skip_the_self_reference():
    fp = _script()
    assert fp._groups(REQUIRES) == [("core", "pin", ()), ("core", "yourdfpy", ()),
                                    ("symbolic", "sympy", ())]


def test_report_of_this_environment_lists_the_core():
    """The running environment (CI installs urdfdyn into it before the tests)."""
    fp = _script()
    text = fp.report()
    if text == "urdfdyn is not installed in this environment":
        pytest.skip(text)
    rows = {line.split()[0]: line.split()[1] for line in text.splitlines()[2:] if line.strip()}
    assert rows["pin"] == "core" and rows["numpy"] == "core"
    assert "total of installed distributions" in text

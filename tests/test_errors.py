"""The exception family: one root, every error exported from urdfdyn.errors, and the "where" of
a message kept as structured attributes (path, line, link, joint), not only written into text."""

from __future__ import annotations

import ast
import inspect
import pathlib

import pytest

import urdfdyn as ud
from urdfdyn import errors

SRC = pathlib.Path(ud.__file__).resolve().parent
ERRORS = {name for name, obj in vars(errors).items()
          if inspect.isclass(obj) and issubclass(obj, errors.UrdfDynError)}


def test_every_error_is_exported_and_shares_the_root():
    assert set(errors.__all__) == ERRORS
    for name in errors.__all__:
        cls = getattr(errors, name)
        err = cls("x", "y") if name == "OutputError" else (
            cls("x", step=0, time=0.0) if name == "SimulationDiverged" else cls("x"))
        assert isinstance(err, ud.UrdfDynError)
        assert all(hasattr(err, a) for a in ("path", "line", "link", "joint"))


def test_no_exception_class_is_defined_outside_errors_py():
    strays = []
    for path in SRC.rglob("*.py"):
        if path.name == "errors.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ClassDef) and any(
                    (isinstance(b, ast.Name) and (b.id.endswith(("Error", "Exception")) or
                                                  b.id in ERRORS)) for b in node.bases):
                strays.append(f"{path.relative_to(SRC)}:{node.lineno} {node.name}")
    assert strays == []


def _names_in_message(call: ast.Call) -> set[str]:
    """Which of joint/link a raise's f-string message names with a value: "joint {name!r}"."""
    if not call.args or not isinstance(call.args[0], ast.JoinedStr):
        return set()
    found = set()
    parts = call.args[0].values
    # consecutive pairs: the shorter parts[1:] ends the zip one early, as intended
    for before, after in zip(parts, parts[1:], strict=False):
        if isinstance(before, ast.Constant) and isinstance(after, ast.FormattedValue):
            words = str(before.value).rstrip(" '\"(").split()
            if words and words[-1] in ("joint", "link"):
                found.add(words[-1])
    return found


def test_a_message_that_names_a_joint_or_link_also_sets_the_attribute():
    """``raise InvalidUrdf(f"joint {name!r} ...")`` must pass ``joint=name`` too (callers read
    ``exc.joint`` instead of parsing the message). Planar-arm link indices count for ``link``."""
    missing = []
    for path in SRC.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not (isinstance(node, ast.Raise) and isinstance(node.exc, ast.Call)):
                continue
            func = node.exc.func
            name = func.id if isinstance(func, ast.Name) else getattr(func, "attr", "")
            if name not in ERRORS:
                continue
            given = {k.arg for k in node.exc.keywords}
            for attr in _names_in_message(node.exc) - given:
                missing.append(f"{path.relative_to(SRC)}:{node.lineno} {name} names a {attr} "
                               f"but passes no {attr}=")
    assert missing == []


@pytest.mark.parametrize("cls", [errors.InvalidUrdf, errors.UnsupportedJoint])
def test_urdf_errors_prefix_the_location(cls):
    err = cls("bad axis", path="robot.urdf", line=12, joint="elbow")
    assert str(err) == "robot.urdf:12: bad axis"
    assert (err.path, err.line, err.joint, err.link) == ("robot.urdf", 12, "elbow", None)


def test_errors_raised_through_helpers_keep_their_attributes(tmp_path):
    """Errors built by helpers (not a literal ``raise X(f"...")``) fill the attributes too."""
    text = ud.PlanarArm.preset("planar_2dof").to_urdf()
    start = text.index("<inertial>", text.index('<link name="link2"'))
    end = text.index("</inertial>", start) + len("</inertial>")
    path = tmp_path / "no_inertial.urdf"
    path.write_text(text[:start] + text[end:])
    with pytest.raises(errors.InvalidUrdf) as info:
        ud.PlanarArm.from_urdf(path)
    err = info.value
    assert (err.link, err.joint) == ("link2", "joint2") and err.path == str(path)
    assert err.line is not None and str(err).startswith(f"{path}:{err.line}: ")

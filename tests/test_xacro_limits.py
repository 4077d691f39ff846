"""xacro expansions are bounded while they run: elements, evaluated text, nesting; clean errors."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

import urdfdyn as ud
from urdfdyn.errors import InvalidUrdf
from urdfdyn.model import _xacro_run
from urdfdyn.model.limits import MAX_XACRO_ELEMENTS, MAX_XACRO_TEXT_BYTES
from urdfdyn.model.xacro import expand_xacro

HEAD = '<?xml version="1.0"?>\n<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">\n'
LINK = ('<link name="l${p}"><inertial><mass value="1"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>')


def _write(tmp_path: Path, body: str, name: str = "big.urdf.xacro") -> Path:
    path = tmp_path / name
    path.write_text(HEAD + body + "\n</robot>\n", encoding="utf-8")
    return path


def _fan(levels: int, fan: int) -> str:
    """Macros m0..m<levels>, each calling the one below ``fan`` times: fan**levels links."""
    lines = [f'<xacro:macro name="m0" params="p">{LINK}</xacro:macro>']
    for k in range(1, levels + 1):
        calls = "".join(f'<xacro:m{k - 1} p="${{p}}_{i}"/>' for i in range(fan))
        lines.append(f'<xacro:macro name="m{k}" params="p">{calls}</xacro:macro>')
    lines.append(f'<xacro:m{levels} p="x"/>')
    return "\n".join(lines)


def _doubling_blocks(levels: int) -> str:
    """Each macro inserts its block twice into the block it passes down: 2**levels links."""
    lines = ['<xacro:macro name="d0" params="*b"><xacro:insert_block name="b"/></xacro:macro>']
    for k in range(1, levels + 1):
        lines.append(f'<xacro:macro name="d{k}" params="*b"><xacro:d{k - 1}><g>'
                     '<xacro:insert_block name="b"/><xacro:insert_block name="b"/></g>'
                     f'</xacro:d{k - 1}></xacro:macro>')
    lines.append(f'<xacro:d{levels}><link name="x"/></xacro:d{levels}>')
    return "\n".join(lines)


def _chain(depth: int) -> str:
    """A recursive macro adding one link and joint per call, ``depth`` calls deep."""
    return ('<link name="l0"/>\n<xacro:macro name="chain" params="n">\n'
            '<link name="l${n}"/><joint name="j${n}" type="revolute"><parent link="l${n-1}"/>'
            '<child link="l${n}"/><axis xyz="0 0 1"/>'
            '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>\n'
            f'<xacro:if value="${{n &lt; {depth}}}">\n<xacro:chain n="${{n+1}}"/>\n</xacro:if>\n'
            '</xacro:macro>\n<xacro:chain n="1"/>')


def _xacro_state():
    import xacro
    from xacro import substitution_args

    return (xacro.parse, xacro.eval_text, xacro.replace_node, xacro.macrostack, xacro.filestack,
            substitution_args._eval, dict(xacro.substitution_args_context))


def test_the_readme_states_the_limits_the_code_has():
    readme = (Path(__file__).parents[1] / "README.md").read_text(encoding="utf-8")
    rows = {name: next(line for line in readme.splitlines()
                       if line.startswith("|") and f"`{name}`" in line)
            for name in ("MAX_XACRO_ELEMENTS", "MAX_XACRO_TEXT_BYTES")}
    assert f"| {MAX_XACRO_ELEMENTS:,} (`MAX_XACRO_ELEMENTS`)" in rows["MAX_XACRO_ELEMENTS"]
    assert f"| {MAX_XACRO_TEXT_BYTES // 2**20} MiB (`MAX_XACRO_TEXT_BYTES`)" in \
        rows["MAX_XACRO_TEXT_BYTES"]


@pytest.mark.parametrize(("body", "macro"), [
    (_fan(7, 10), "m"),                 # 10 million links asked for by nested macro calls
    (_doubling_blocks(40), "d"),        # 2**40 links asked for through blocks, 41 macro calls
])
def test_an_expansion_too_large_stops_while_it_runs(tmp_path, monkeypatch, body, macro):
    # a lower limit keeps the test fast; without any limit these files would run for days
    monkeypatch.setattr(_xacro_run, "MAX_XACRO_ELEMENTS", 2_000)
    path = _write(tmp_path, body)
    before = _xacro_state()
    with pytest.raises(InvalidUrdf) as info:
        expand_xacro(path)
    message = str(info.value)
    assert message.startswith(f"{path}:") and "\n" not in message, message
    assert f"{path} expands to more than 2,000 elements (MAX_XACRO_ELEMENTS" in message
    assert f"stopped instantiating macro '{macro}" in message
    assert info.value.line is not None            # the call of the outermost macro
    call = path.read_text(encoding="utf-8").splitlines()[info.value.line - 1]
    assert f"<xacro:{macro}" in call
    assert _xacro_state() == before               # xacro's globals put back after a refusal


def test_a_file_well_inside_the_limit_expands(tmp_path):
    expansion = expand_xacro(_write(tmp_path, _fan(2, 30)))   # 900 links, ~5,000 elements
    assert expansion.text.count("<link ") == 900


def test_includes_in_a_macro_count_too(tmp_path, monkeypatch):
    # the macros' bodies make ~3,200 elements, the 1,000 includes of 50 links 51,000
    monkeypatch.setattr(_xacro_run, "MAX_XACRO_ELEMENTS", 10_000)
    links = "".join(f'<link name="a${{p}}_{i}"/>' for i in range(50))
    (tmp_path / "part.xacro").write_text(
        f'<robot xmlns:xacro="http://www.ros.org/wiki/xacro">{links}</robot>\n', encoding="utf-8")
    body = _fan(3, 10).replace(LINK, '<xacro:include filename="part.xacro"/>')
    with pytest.raises(InvalidUrdf, match=r"expands to more than 10,000 elements .*: stopped "
                                          r"reading \S*part\.xacro while instantiating macro "
                                          r"'m0', 4 calls deep \(called from m3 > m2 > m1\)"):
        expand_xacro(_write(tmp_path, body))


def test_the_files_own_elements_count_too(tmp_path, monkeypatch):
    monkeypatch.setattr(_xacro_run, "MAX_XACRO_ELEMENTS", 2_000)
    flat = "\n".join(LINK.replace("${p}", str(i)) for i in range(1_000))   # 4,000 elements
    path = _write(tmp_path, flat)
    with pytest.raises(InvalidUrdf, match=r"expands to more than 2,000 elements .*: stopped "
                                          r"reading \S*big\.urdf\.xacro;"):
        expand_xacro(path)


def test_evaluated_text_is_bounded_too(tmp_path, monkeypatch):
    monkeypatch.setattr(_xacro_run, "MAX_XACRO_TEXT_BYTES", 100_000)
    body = ('<xacro:property name="s" value="${\'x\' * 1000}"/>\n'
            + _fan(3, 10).replace('name="l${p}"', 'name="l${p}${s}"'))
    with pytest.raises(InvalidUrdf, match=r"expands to more than 100,000 characters of "
                                          r"evaluated text \(MAX_XACRO_TEXT_BYTES"):
        expand_xacro(_write(tmp_path, body))


def test_deep_macro_recursion_is_a_clear_one_line_error(tmp_path):
    limit = sys.getrecursionlimit()
    ok = ud.load(_write(tmp_path, _chain(120), "ok.urdf.xacro"), geometry=False)
    assert ok.nv == 120
    path = _write(tmp_path, _chain(5_000))
    with pytest.raises(InvalidUrdf) as info:
        expand_xacro(path)
    message = str(info.value)
    assert "macros nested deeper than Python's recursion limit allows (" in message
    assert "instantiating macro 'chain'" in message and "\n" not in message
    assert "maximum recursion depth" not in message
    assert info.value.path == str(path)
    line = path.read_text(encoding="utf-8").splitlines()[info.value.line - 1]
    assert "<xacro:chain" in line                 # the recursive call
    assert sys.getrecursionlimit() == limit       # urdfdyn does not raise Python's limit


def test_an_include_that_includes_itself_is_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _write(tmp_path, '<link name="a"/>\n<xacro:include filename="loop.xacro"/>', "loop.xacro")
    with pytest.raises(InvalidUrdf, match=r"^loop\.xacro:4: xacro: includes nested deeper than "
                                          r"Python's recursion limit allows \(\d+ files deep, "
                                          r"loop\.xacro included again and again"):
        expand_xacro("loop.xacro")


def test_a_missing_include_says_it_once(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _write(tmp_path, '<link name="a"/>\n<xacro:include filename="missing_part.xacro"/>', "m.xacro")
    with pytest.raises(InvalidUrdf) as info:
        expand_xacro("m.xacro")
    assert str(info.value) == ("m.xacro:4: xacro: cannot include missing_part.xacro: no such "
                               "file or directory")

"""Every shell and Python block of README.md runs as pasted, in order, in a fresh folder.

What runs, and how (the README says the same under "The README is tested"):

- The folder is a fresh copy of the repository's tracked files (``git ls-files``; without git, the
  tree minus caches and build output) in a temporary directory: a reader's fresh clone.
- Fenced blocks are run in the order they appear. Every fence must name its kind (a bare fence
  is an error, so no command hides in one): ```` ```bash ```` (or ``sh``, ``shell``) blocks run
  with ``bash -e`` (stop at the first failing command), ```` ```python ```` (or ``py``) blocks
  each in a fresh ``python`` process (so each Python block carries its own imports: a reader may
  paste any one alone; files written by earlier blocks are there, variables are not). Output and
  other kinds (``text``, ``latex``, ``json``, ``html``, ...) are not run.
- Markers, an HTML comment on the line before a block:
  ``<!-- readme: browser -->`` the block needs a browser (or serves one forever): not run;
  ``<!-- readme: exit N -->`` the block stops with exit code N (a command shown failing on
  purpose: it is the block's last command, and the test checks the code).
  There is no network marker: no block may need the network.
- The two set-up commands (``## Set up``) are what CI runs before the tests: the install is not
  repeated; the first command's part after ``pip install . &&`` (``urdfdyn demo``) is run, since
  later blocks read its folder; the second (the test suite) is not.
- ``urdfdyn`` and ``python`` are this checkout's (``PYTHONPATH`` = its ``src``), so the test
  checks the code beside the README, installed or not.
"""

from __future__ import annotations

import os
import pathlib
import re
import shutil
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parent.parent
RUNNABLE = {"bash": "bash", "sh": "bash", "shell": "bash", "python": "python", "py": "python"}
"""Fence kinds that run, and as what; every other named kind (text, latex, json, html, ...) is
shown, not run."""
MARKER = re.compile(r"<!--\s*readme:\s*(.*?)\s*-->")
FENCE = re.compile(r"^```(\S*)\s*$")
BLOCK_TIMEOUT = 600.0
"""Seconds one block may take (the slowest, the default `urdfdyn bench` sweep, takes ~1 min)."""


def blocks(text: str) -> list[dict]:
    """The fenced blocks of a Markdown text, in order: lang, body, first line (1-based), markers.

    Raises:
        ValueError: a fence without a kind, or an unclosed fence (naming the line).
    """
    lines = text.splitlines()
    out, i = [], 0
    while i < len(lines):
        match = FENCE.match(lines[i])
        if not match:
            i += 1
            continue
        lang, start = match.group(1), i + 1
        if not lang:
            raise ValueError(f"README.md:{start}: a fence without a kind; write ```bash, "
                             "```python (they run) or ```text (output, not run)")
        j = i + 1
        while j < len(lines) and lines[j].rstrip() != "```":
            j += 1
        if j == len(lines):
            raise ValueError(f"README.md:{start}: unclosed ``` fence")
        k = i - 1
        while k >= 0 and not lines[k].strip():
            k -= 1
        markers = MARKER.findall(lines[k]) if k >= 0 else []
        out.append({"lang": lang, "body": "\n".join(lines[i + 1:j]) + "\n", "line": start,
                    "markers": markers})
        i = j + 1
    return out


def setup_lines(text: str) -> set[int]:
    """First lines of the blocks of the ``## Set up`` section."""
    head = text.index("\n## Set up")
    end = text.index("\n## ", head + 1)
    first = text.count("\n", 0, head) + 2
    return {b["line"] + first - 1 for b in blocks(text[head + 1:end])}


def fresh_copy(dest: pathlib.Path) -> None:
    """Copy the repository's tracked files (a fresh clone's content) into ``dest``."""
    try:
        listed = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                                check=True).stdout.decode().split("\0")
        files = [f for f in listed if f and (ROOT / f).is_file()]
    except (OSError, subprocess.CalledProcessError):
        skip = {".git", "__pycache__", ".pytest_cache", ".mypy_cache", ".ruff_cache", "build",
                "urdfdyn-demo"}
        files = [str(p.relative_to(ROOT)) for p in ROOT.rglob("*")
                 if p.is_file() and not skip.intersection(p.relative_to(ROOT).parts)
                 and ".egg-info" not in str(p)]
    for name in files:
        target = dest / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target)


def environment(bindir: pathlib.Path) -> dict:
    """The blocks' environment: this checkout's code first, a non-interactive plot backend."""
    bindir.mkdir(exist_ok=True)
    shim = bindir / "urdfdyn"
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m urdfdyn "$@"\n')
    shim.chmod(0o755)
    py = bindir / "python"
    if not py.exists():
        py.symlink_to(sys.executable)
    env = dict(os.environ)
    env["PATH"] = f"{bindir}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT / "src"), env.get("PYTHONPATH", "")]).rstrip(
        os.pathsep)
    env["MPLBACKEND"] = "Agg"
    env.pop("URDFDYN_DEBUG", None)
    return env


def plan(text: str) -> list[dict]:
    """The blocks to run, in order, each with ``cmd`` (argv), ``input`` and ``expect`` (exit)."""
    setup = setup_lines(text)
    steps = []
    for block in blocks(text):
        markers = block["markers"]
        lang = RUNNABLE.get(block["lang"])
        if lang is None:
            continue
        unknown = [m for m in markers if m != "browser" and not re.fullmatch(r"exit \d+", m)]
        if unknown:
            raise ValueError(f"README.md:{block['line']}: unknown marker(s) {unknown}; "
                             "known: 'browser', 'exit N'")
        if "browser" in markers:
            continue
        body = block["body"]
        if block["line"] in setup:
            if "pytest" in body:
                continue            # the test suite itself: what runs this test
            body = re.sub(r"^pip install \S+ && ", "", body)   # installed already (CI)
        expect = next((int(m.split()[1]) for m in markers if m.startswith("exit ")), 0)
        cmd = ["bash", "-e"] if lang == "bash" else [sys.executable, "-"]
        steps.append({"line": block["line"], "lang": lang, "cmd": cmd, "input": body,
                      "expect": expect, "setup": block["line"] in setup})
    return steps


def _placeholders(body: str) -> list[str]:
    """Shell lines (comments cut) with a ``...``/``…`` argument or an ``<ANGLE>`` placeholder."""
    bad = []
    for line in body.splitlines():
        code = re.split(r"(?:^|\s)#", line, maxsplit=1)[0]
        if any(tok in ("...", "…") for tok in code.split()) or re.search(r"<[A-Za-z_]+>", code):
            bad.append(line)
    return bad


def test_blocks_are_found_and_marked():
    """The parser sees every block of the README, knows every kind and marker, and no shell
    block has a placeholder argument."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    steps = plan(text)
    assert len(steps) >= 20
    bad = [(s["line"], line) for s in steps if s["lang"] == "bash"
           for line in _placeholders(s["input"])]
    assert bad == []
    assert _placeholders("urdfdyn simulate a.urdf ... -o run.npz  # fine: ...\n") != []
    assert blocks("x\n<!-- readme: exit 1 -->\n```bash\nfalse\n```\n")[0]["markers"] == \
        ["exit 1"]
    with pytest.raises(ValueError, match="without a kind"):
        blocks("```\nls\n```\n")
    with pytest.raises(ValueError, match="unknown marker"):
        plan("x\n## Set up\n\n## Next\n<!-- readme: network -->\n```bash\ncurl x\n```\n")


def test_sample_check_report_is_current(monkeypatch, capsys):
    """The Quick start's sample `urdfdyn check` table is what the command prints now."""
    from urdfdyn.cli.main import main

    text = (ROOT / "README.md").read_text(encoding="utf-8")
    head = "PASS: lagrangian vs pinocchio, 2 DOF, 1000 random states (seed 0)"
    (sample,) = [b["body"] for b in blocks(text) if b["body"].startswith(head)]
    monkeypatch.chdir(ROOT)
    assert main(["check", "urdf/planar_2dof.urdf", "--engine", "lagrangian"]) == 0
    assert capsys.readouterr().out == sample


@pytest.mark.slow
def test_every_readme_block_runs(tmp_path):
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    steps = plan(text)
    work = tmp_path / "repo"
    work.mkdir()
    fresh_copy(work)
    env = environment(tmp_path / "bin")
    failures, timings = [], []
    only = os.environ.get("URDFDYN_README_FROM")   # debugging: from this line (and the set-up)
    for step in steps:
        if only and step["line"] < int(only) and not step["setup"]:
            continue
        start = time.perf_counter()
        try:
            done = subprocess.run(step["cmd"], input=step["input"], cwd=work, env=env,
                                  capture_output=True, text=True, timeout=BLOCK_TIMEOUT)
            code, out, err = done.returncode, done.stdout, done.stderr
        except subprocess.TimeoutExpired as exc:
            code, out, err = "timeout", str(exc.stdout or ""), str(exc.stderr or "")
        timings.append((time.perf_counter() - start, step["line"]))
        if code != step["expect"]:
            failures.append(f"README.md:{step['line']} ({step['lang']}): exit {code}, expected "
                            f"{step['expect']}\n--- block\n{step['input']}--- stdout (tail)\n"
                            f"{out[-1500:]}\n--- stderr (tail)\n{err[-2500:]}")
    slowest = ", ".join(f"line {line} {t:.0f} s" for t, line in sorted(timings)[::-1][:5])
    print(f"{len(timings)} blocks in {sum(t for t, _ in timings):.0f} s; slowest: {slowest}")
    assert not failures, f"{len(failures)} README block(s) failed:\n\n" + "\n\n".join(failures)

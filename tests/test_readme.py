"""The README's two set-up commands exist, and .ci/run runs the test command verbatim."""

from __future__ import annotations

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parent.parent


def _setup_commands():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## Set up", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```bash\n(.*?)\n```", section, flags=re.S)


def test_exactly_two_setup_commands():
    commands = _setup_commands()
    assert len(commands) == 2
    assert commands[0].startswith("pip install . && urdfdyn ")
    assert "pytest" in commands[1]


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert _setup_commands()[1] in ci.splitlines()


def test_what_is_inside_names_every_module():
    """The README's layout drawing stays true: every package and module of src/urdfdyn appears in
    it under its folder (a new module without a line there fails this test)."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split("## What is inside", 1)[1].split("\n## ", 1)[0]
    drawing = section.split("```", 2)[1]
    package = ROOT / "src" / "urdfdyn"
    blocks: dict[str, str] = {}
    current = ""
    for line in drawing.splitlines():
        head = line[:16].strip()
        if head.endswith("/") or head.endswith(".py"):
            current = head
        blocks[current] = blocks.get(current, "") + " " + line[16:]
    missing = []
    for path in sorted(package.rglob("*.py")):
        rel = path.relative_to(package)
        if len(rel.parts) == 1:
            if rel.name not in ("__init__.py", "__main__.py", "_version.py") and \
                    rel.name not in blocks:
                missing.append(str(rel))
            continue
        folder, stem = f"{rel.parts[0]}/", path.stem
        if stem == "__init__":
            if folder not in blocks:
                missing.append(folder)
        elif not re.search(rf"(?<![\w.]){re.escape(stem)}\b", blocks.get(folder, "")):
            missing.append(str(rel))
    assert missing == []

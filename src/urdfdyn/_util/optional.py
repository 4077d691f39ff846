"""Optional dependencies: :func:`require` says exactly which extra to install when one is missing.

The extras of ``pyproject.toml``: ``symbolic`` (sympy, lark: ``urdfdyn derive``, ``check
--formula/--latex``, the planar base parameters of ``check --regressor``, ``urdfdyn.symbolic``),
``notebook`` (running the example notebook's
test), ``video``, ``peers``, ``cluster``.
"""

from __future__ import annotations

import importlib

from ..errors import MissingDependency

__all__ = ["EXTRA_OF", "require", "install_hint"]

EXTRA_OF = {"sympy": "symbolic", "lark": "symbolic", "nbclient": "notebook",
            "ipykernel": "notebook", "imageio": "video", "imageio_ffmpeg": "video",
            "playwright": "video", "dask": "cluster", "distributed": "cluster"}
"""Importable module -> the extra of urdfdyn that installs it."""


def install_hint(extra: str) -> str:
    """The one command that installs ``extra`` (installed from PyPI, or from a checkout)."""
    return f'pip install "urdfdyn[{extra}]" (from a checkout: pip install ".[{extra}]")'


def require(module: str, what: str) -> None:
    """Import ``module`` or raise :class:`~urdfdyn.errors.MissingDependency` naming the extra.

    Args:
        module: the importable name (``"sympy"``).
        what: the feature that needs it, for the message (``"urdfdyn derive"``).

    Raises:
        MissingDependency: one line: what needs which package, and the command installing it.
    """
    try:
        importlib.import_module(module)
    except ImportError:
        extra = EXTRA_OF.get(module, "")
        hint = install_hint(extra) if extra else f"pip install {module}"
        raise MissingDependency(f"{what} needs {module}, which is not installed; install it "
                                f"with: {hint}", module=module, extra=extra) from None

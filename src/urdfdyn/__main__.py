"""``python -m urdfdyn``: the same as the ``urdfdyn`` command."""

from .cli import entry_point

entry_point()

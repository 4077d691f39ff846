"""Sub-commands of the ``urdfdyn`` CLI, one module each (``register(subparsers)``)."""

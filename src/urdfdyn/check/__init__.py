"""Checking a user's dynamics against a reference: :func:`~urdfdyn.check.crosscheck.crosscheck`
compares term by term, :mod:`~urdfdyn.check.diagnosis` names the mistake, and
:class:`~urdfdyn.check.report.CrosscheckReport` renders itself as text, Markdown or JSON."""

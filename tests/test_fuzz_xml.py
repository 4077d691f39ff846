"""Fuzzing the XML around the numbers: foreign namespaces, encodings, one-letter typos of every
URDF element and attribute name.

Checked here (holds today): every case gives a model or a urdfdyn error and the CLI exits 0, 1
or 2; namespaced elements urdfdom also ignores (prefixed) keep the file's model; UTF-16/32 files
are refused. Foreign default-namespace elements, non-UTF-8 declared encodings and typos that
load unnoticed are issue 10's points 1-2: ``scripts/fuzz_report.py`` checks them.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from support.fuzz_inputs import encoding_cases, namespace_cases, one_letter_edits, typo_cases
from support.fuzz_runs import urdf_record

NAMESPACES = list(namespace_cases())
ENCODINGS = list(encoding_cases())
TYPOS = list(typo_cases())


@pytest.mark.parametrize("label,text", NAMESPACES, ids=[c[0] for c in NAMESPACES])
def test_namespaced_elements_give_a_model_or_an_error_and_exit_0_1_2(label, text, tmp_path):
    record = urdf_record(label, text, tmp_path, fidelity=False)
    assert record["outcome"] in ("ok", "urdfdyn-error")
    assert not record["violations"], record


@pytest.mark.parametrize("label", ["prefixed <x:inertial> before the real one",
                                   "foreign-ns attribute x:value beside value",
                                   "xacro namespace declared on <robot> (common, valid)"])
def test_names_every_reader_ignores_keep_the_file_s_model(label):
    record = urdf_record(label, dict(NAMESPACES)[label])
    assert record["outcome"] == "ok" and not record["violations"], record


@pytest.mark.parametrize("label,data", ENCODINGS, ids=[c[0] for c in ENCODINGS])
def test_encodings_give_a_model_or_an_error_and_exit_0_1_2(label, data, tmp_path):
    record = urdf_record(label, data, tmp_path, fidelity=False)
    assert record["outcome"] in ("ok", "urdfdyn-error")
    assert not record["violations"], record
    if label.startswith(("UTF-16 ", "UTF-32")):
        assert record["outcome"] == "urdfdyn-error", record


def test_one_letter_edits_are_typos_not_urdf_names():
    edits = one_letter_edits("origin")
    assert {"orgin", "oirgin", "origins", "originn"} <= set(edits)
    assert "origin" not in edits and "inertia" not in one_letter_edits("inertial")


@settings(max_examples=40)
@given(index=st.integers(0, len(TYPOS) - 1))
def test_typos_give_a_model_or_a_urdfdyn_error_and_exit_0_1_2(index):
    label, _line, text = TYPOS[index]
    with tempfile.TemporaryDirectory() as tmp:
        record = urdf_record(label, text, Path(tmp), fidelity=False)
    assert record["outcome"] in ("ok", "urdfdyn-error"), record
    assert not record["violations"], record

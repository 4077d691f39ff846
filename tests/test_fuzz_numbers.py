"""Fuzzing number grammars: every numeric attribute of a URDF re-spelled (whitespace, entities,
underscores, Unicode digits, +, exponents, hex, nan/inf).

Holds today and checked here: spellings both Python's float() and urdfdom read give exactly the
file's model in Pinocchio; every spelling gives a model or a urdfdyn error, and the CLI exits 0, 1
or 2. The fidelity of the other spellings (urdfdom drops what Python reads) is issue 10's point 1:
``scripts/fuzz_report.py --only numbers`` checks it.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from support.fuzz_inputs import PLAIN_STYLES, STYLES, numeric_sites, respell
from support.fuzz_runs import urdf_record
from support.urdfgen import RICH_URDF

SITES = numeric_sites(RICH_URDF)


def test_the_base_has_every_numeric_attribute_but_mimic_and_mesh():
    from support.fuzz_inputs import NUMERIC
    present = {(tag, attr) for _, tag, attr in SITES}
    wanted = {(tag, attr) for tag, attrs in NUMERIC.items() for attr in attrs
              if tag not in ("mimic", "mesh")}   # both need more than one link or a file
    assert wanted <= present, sorted(wanted - present)


@settings(max_examples=30)
@given(site=st.sampled_from(SITES), style=st.sampled_from(sorted(PLAIN_STYLES)))
def test_spellings_both_readers_take_give_the_file_s_model(site, style):
    record = urdf_record(f"{site} {style}", respell(RICH_URDF, site, style))
    assert record["outcome"] == "ok", record
    assert not record["violations"], record


@settings(max_examples=25)
@given(site=st.sampled_from(SITES), style=st.sampled_from(STYLES))
def test_every_spelling_gives_a_model_or_a_urdfdyn_error_and_exit_0_1_2(site, style):
    with tempfile.TemporaryDirectory() as tmp:
        record = urdf_record(f"{site} {style}", respell(RICH_URDF, site, style), Path(tmp),
                             fidelity=False)
    assert record["outcome"] in ("ok", "urdfdyn-error"), record
    assert not record["violations"], record


def test_respell_changes_only_the_spelling():
    """The generator itself: Python's float reads every re-spelled scalar to the same value."""
    from lxml import etree
    for site in SITES[:12]:
        for style in PLAIN_STYLES:
            root = etree.fromstring(respell(RICH_URDF, site, style).encode())
            old = etree.fromstring(RICH_URDF.encode())
            a = [float(x) for x in list(root.iter())[site[0]].get(site[2]).split()]
            b = [float(x) for x in list(old.iter())[site[0]].get(site[2]).split()]
            assert a == b, (site, style)   # exact: a re-spelling, not a new value


@settings(max_examples=15)
@given(seed=st.integers(0, 2**32 - 1), style=st.sampled_from(sorted(PLAIN_STYLES)),
       pick=st.integers(0, 10**6))
def test_plain_spellings_on_random_trees_give_the_file_s_model(seed, style, pick):
    import numpy as np

    from support.urdfgen import random_tree_urdf
    rng = np.random.default_rng(seed)
    text = random_tree_urdf(rng, int(rng.integers(1, 6)), int(rng.integers(0, 3)))
    sites = numeric_sites(text)
    record = urdf_record(f"tree {seed} {style}", respell(text, sites[pick % len(sites)], style))
    assert record["outcome"] == "ok" and not record["violations"], record

"""Safe reading: screening, strict parsing with line numbers, clear errors."""

from __future__ import annotations

import pytest

import urdfdyn as ud
from urdfdyn.model.urdf_text import MAX_URDF_BYTES, read_urdf


def test_malformed_xml_reports_file_and_line(tmp_path):
    path = tmp_path / "broken.urdf"
    path.write_text('<?xml version="1.0"?>\n<robot name="r">\n  <link name="a">\n</robot>\n')
    with pytest.raises(ud.errors.InvalidUrdf, match=r"broken\.urdf:4: malformed XML") as info:
        read_urdf(path)
    assert info.value.line == 4


@pytest.mark.parametrize("text", [
    '<?xml version="1.0"?>\n<!DOCTYPE robot [<!ENTITY x SYSTEM "file:///etc/passwd">]>\n'
    '<robot name="r">&x;</robot>',
    '<!DOCTYPE lolz [<!ENTITY lol "lol"><!ENTITY lol2 "&lol;&lol;&lol;">]><robot name="&lol2;"/>',
])
def test_doctype_and_entities_are_refused_before_parsing(tmp_path, text):
    path = tmp_path / "evil.urdf"
    path.write_text(text)
    with pytest.raises(ud.errors.InvalidUrdf, match="declaration is not allowed"):
        read_urdf(path)


def test_other_bad_files(tmp_path):
    with pytest.raises(ud.errors.InvalidUrdf, match="no such file"):
        read_urdf(tmp_path / "missing.urdf")
    with pytest.raises(ud.errors.InvalidUrdf, match="is a directory"):
        read_urdf(tmp_path)
    (tmp_path / "html.urdf").write_text("<html/>")
    with pytest.raises(ud.errors.InvalidUrdf, match="root element must be <robot>, got <html>"):
        read_urdf(tmp_path / "html.urdf")
    big = tmp_path / "big.urdf"
    with open(big, "wb") as handle:
        handle.truncate(MAX_URDF_BYTES + 1)
    with pytest.raises(ud.errors.InvalidUrdf, match="more than the"):
        read_urdf(big)
    (tmp_path / "empty.urdf").write_text("")
    with pytest.raises(ud.errors.InvalidUrdf, match="malformed XML"):
        read_urdf(tmp_path / "empty.urdf")

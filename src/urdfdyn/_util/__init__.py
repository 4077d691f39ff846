"""Small infrastructure shared by every family: atomic files, text tables, JSON, validation."""

"""Cross-checks of a dynamics engine against a reference (Pinocchio), with diagnoses."""

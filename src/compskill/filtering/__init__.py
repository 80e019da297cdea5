"""compskill.filtering."""

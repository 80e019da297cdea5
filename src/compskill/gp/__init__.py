"""compskill.gp."""

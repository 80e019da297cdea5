"""compskill.runtime."""

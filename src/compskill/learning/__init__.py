"""compskill.learning."""

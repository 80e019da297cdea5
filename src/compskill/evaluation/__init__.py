"""compskill.evaluation."""

"""compskill.petri."""

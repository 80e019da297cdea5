"""compskill.mentors."""

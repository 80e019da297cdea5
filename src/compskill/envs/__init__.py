"""compskill.envs."""

"""A one-dimensional reach at 100 Hz as a user's own compskill task (env, mentor, skill file,
TaskSpec), found by reference: ``compskill record --task reach_plugin.task:TASK``."""

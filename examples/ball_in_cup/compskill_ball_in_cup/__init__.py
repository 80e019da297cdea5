"""Ball-in-a-cup, the kendama's first trick, as a compskill task plug-in.

The world is DeepMind Control's own ``ball_in_cup`` model, read from the installed
``dm-control`` package (:mod:`compskill_ball_in_cup.model`); compskill learns the skill through
its task interface only (``docs/adding_a_skill.md`` walks through these files).
"""

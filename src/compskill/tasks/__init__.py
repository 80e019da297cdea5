"""The built-in tasks, one package each; the only part of compskill that knows a task.

* :mod:`compskill.tasks.pendulum`: the inverted-pendulum swing-up and balance
  (``compskill/PendulumSwingUp-v0``, skill ``pendulum_swingup``).
* :mod:`compskill.tasks.nunchaku`: the nunchaku flipping challenge
  (``compskill/NunchakuFlip-v0``, skill ``nunchaku_flip``, the paper's Fig. 5).

Each package holds its environment (``env.py``), its simulated mentor (``mentor.py``), its
skill file, its :class:`~compskill.learning.tasks.TaskSpec` (``spec.py``) and its main job
(``demo.py``). They are offered through the ``compskill.tasks`` entry-point group, the same
way a user's task outside compskill is (``docs/adding_a_task.md``); importing this package
imports none of them.
"""

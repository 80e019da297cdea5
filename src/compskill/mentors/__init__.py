"""Simulated human mentors that demonstrate a skill through the robot's body and label it.

Each task's mentor module offers ``record_demos(n_demos, seed, *, workers=None,
progress=True, env_kwargs=None) -> compskill.data.DemoSet`` (the function ``compskill record``
calls):

* :mod:`compskill.mentors.pendulum`: cart-pole swing-up, ``gentle`` and ``forceful`` styles.

The modules are imported on demand, so importing this package does not load MuJoCo.
"""

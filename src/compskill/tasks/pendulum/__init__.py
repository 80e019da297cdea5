"""The inverted-pendulum swing-up: a MuJoCo cart-pole at 1 kHz (``env``), its simulated
mentor (``mentor``), the skill file ``pendulum_swingup.yaml``, the task (``spec.PENDULUM``)
and its main job (``demo``). Importing this package loads none of them.
"""

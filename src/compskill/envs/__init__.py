"""Gymnasium environments on MuJoCo, registered on import of this package.

* ``compskill/PendulumSwingUp-v0``: cart-pole swing-up and balance at 1 kHz.
* ``compskill/NunchakuFlip-v0``: the nunchaku flipping challenge at 1 kHz.
"""

from gymnasium.envs.registration import register, registry

_ENVS = {
    "compskill/PendulumSwingUp-v0": "compskill.envs.pendulum:PendulumSwingUpEnv",
    "compskill/NunchakuFlip-v0": "compskill.envs.nunchaku:NunchakuFlipEnv",
}

for _id, _entry in _ENVS.items():
    if _id not in registry:
        register(id=_id, entry_point=_entry)

__all__: list[str] = []

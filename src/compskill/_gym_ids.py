"""The Gymnasium ids of compskill's environments, registered by entry-point string.

Registering costs nothing until ``gymnasium.make``: no environment module (nor MuJoCo) is
imported. ``import compskill`` registers them as soon as Gymnasium is imported, before or after
compskill, without importing Gymnasium itself (it takes about a second on a 2-core machine).
"""

from __future__ import annotations

import importlib.machinery
import sys

__all__ = ["ENVS", "register_envs", "register_when_gymnasium_loads"]

#: Gymnasium id -> ``"module:Class"``.
ENVS: dict[str, str] = {
    "compskill/PendulumSwingUp-v0": "compskill.tasks.pendulum.env:PendulumSwingUpEnv",
    "compskill/NunchakuFlip-v0": "compskill.tasks.nunchaku.env:NunchakuFlipEnv",
    "compskill/NunchakuFlip-v1": "compskill.tasks.nunchaku.env:NunchakuFlipCameraEnv",
}

_REGISTRATION = "gymnasium.envs.registration"


def register_envs() -> None:
    """Register :data:`ENVS` with Gymnasium (ids already registered are left as they are).

    A newer version of an id is another observation, not a replacement (``NunchakuFlip-v0``
    is the paper's senses, ``-v1`` adds a camera), so Gymnasium's "is out of date, consider
    upgrading" warning on making an older one is silenced for these ids only.
    """
    import re
    import warnings

    from gymnasium.envs.registration import register, registry

    for env_id, entry_point in ENVS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point)
        warnings.filterwarnings(
            "ignore", message=rf".*The environment {re.escape(env_id)} is out of date"
        )


class _RegisterAfterImport:
    """A meta path finder that finds nothing itself; it wraps the loader of Gymnasium's
    registration module so that :func:`register_envs` runs right after that module is
    executed. (Not an ``importlib.abc.MetaPathFinder`` subclass: importing ``importlib.abc``
    costs more than the rest of ``import compskill``.)"""

    def find_spec(self, fullname: str, path: object, target: object = None) -> object:
        if fullname != _REGISTRATION:
            return None
        sys.meta_path.remove(self)
        spec = importlib.machinery.PathFinder.find_spec(fullname, path)
        if spec is None or spec.loader is None:
            return spec
        loader = spec.loader
        exec_module = loader.exec_module

        def exec_then_register(module: object) -> None:
            exec_module(module)
            try:
                register_envs()
            except Exception as exc:
                import warnings

                warnings.warn(f"compskill: Gymnasium ids not registered: {exc}", stacklevel=2)

        loader.exec_module = exec_then_register  # type: ignore[method-assign]
        return spec


def register_when_gymnasium_loads() -> None:
    """Register now if Gymnasium is already imported, else right after it is."""
    if _REGISTRATION in sys.modules:
        register_envs()
    elif not any(isinstance(f, _RegisterAfterImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _RegisterAfterImport())

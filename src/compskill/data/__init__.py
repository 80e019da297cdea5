"""Demonstration datasets (HDF5, one group per demonstration).

Beside :mod:`~compskill.data.demos`: :mod:`~compskill.data.formats` writes and reads a set as a
Minari dataset, a LeRobotDataset v3 or a robomimic file (one module each, what they share in
:mod:`~compskill.data.exchange`); :mod:`~compskill.data.capture` builds a set from a mentor's
motion capture; :mod:`~compskill.data.recording` helps the simulated mentors record.
"""

from compskill.data.demos import (
    FORMAT,
    FORMAT_VERSION,
    Demonstration,
    DemoSet,
    concat_steps,
    load_demos,
)

__all__ = ["FORMAT", "FORMAT_VERSION", "DemoSet", "Demonstration", "concat_steps", "load_demos"]

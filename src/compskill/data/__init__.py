"""Demonstration datasets (HDF5, one group per demonstration)."""

from compskill.data.demos import (
    FORMAT,
    FORMAT_VERSION,
    Demonstration,
    DemoSet,
    concat_steps,
    load_demos,
)

__all__ = ["FORMAT", "FORMAT_VERSION", "DemoSet", "Demonstration", "concat_steps", "load_demos"]

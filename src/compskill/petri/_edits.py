"""In-place edits of an adaptive Petri net, kept consistent; :mod:`compskill.petri.adapt`
validates the caller's input, calls these and logs each change in the audit log.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from compskill.petri._audit import AdaptationRecord
from compskill.petri.conditions import Condition
from compskill.petri.net import PlaceInfo, TransitionInfo

if TYPE_CHECKING:
    from compskill.petri.apn import AdaptivePetriNet


class NetEdits:
    """Mixin of `AdaptivePetriNet`: add/drop places and transitions, change lambda and C."""

    def _check_new_name(self: AdaptivePetriNet, name: str, what: str) -> None:
        from compskill.petri._parse import NAME_RE

        if not isinstance(name, str) or not NAME_RE.match(name):
            raise ValueError(
                f"{what}: expected a name of letters, digits, '_', '-', '.', got {name!r}"
            )
        if name in self.places or name in self.transitions:
            raise ValueError(f"{what}: name {name!r} is already used in the net")

    def _edit_add_place(self: AdaptivePetriNet, name: str, tokens: int, info: PlaceInfo) -> None:
        self._check_new_name(name, "place")
        self._insert_place(name, tokens)
        self._pinfo.append(info)

    def _edit_drop_place(self: AdaptivePetriNet, name: str) -> None:
        i = self.place_index(name)
        self._remove_place(name)
        del self._pinfo[i]

    def _edit_add_transition(
        self: AdaptivePetriNet,
        name: str,
        pre_col: np.ndarray,
        post_col: np.ndarray,
        prob: float,
        prob0: float,
        condition: Condition,
        info: TransitionInfo,
    ) -> None:
        self._check_new_name(name, "transition")
        condition = self._check_condition(condition, "condition")
        info = self._check_tinfo(info, "transition_info")
        self._lam = np.append(self._lam, prob)
        self._lam0 = np.append(self._lam0, prob0)
        self._conds.append(condition)
        self._tinfo.append(info)
        self._insert_transition(name, pre_col, post_col)

    def _edit_drop_transition(self: AdaptivePetriNet, name: str) -> None:
        j = self.transition_index(name)
        self._lam = np.delete(self._lam, j)
        self._lam0 = np.delete(self._lam0, j)
        del self._conds[j]
        del self._tinfo[j]
        self._remove_transition(name)

    def _edit_transition(
        self: AdaptivePetriNet,
        j: int,
        *,
        prob: float | None = None,
        prob0: float | None = None,
        condition: Condition | None = None,
        duration: float | None = None,
    ) -> None:
        if duration is not None:
            self._tinfo[j] = dataclasses.replace(self._tinfo[j], duration=duration)
        if condition is not None:
            self._conds[j] = self._check_condition(condition, "condition")
        if prob is not None:
            self._lam[j] = prob
        if prob0 is not None:
            self._lam0[j] = prob0
        self._invalidate()

    def _log(self: AdaptivePetriNet, record: AdaptationRecord) -> None:
        self._audit.append(record)

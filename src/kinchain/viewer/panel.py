"""The joint sliders of a viewer: one per joint within its limits, and a home button.

Revolute joints are shown in degrees, prismatic ones in metres; an unlimited joint gets
+-180 degrees or +-1 m. :meth:`JointSliders.show` moves the sliders to ``q`` without calling
back (the viewer calls it after every change of ``q``, whatever made it). A value from the
page is clipped to its slider's range; one the viewer refuses (NaN) is dropped
(:func:`~.guard.from_page`) and the sliders go back to the last ``q`` shown.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, cast

import numpy as np

from ..errors import KinchainError
from .guard import from_page


class JointSliders:
    """Sliders for joints ``names`` (``kinds`` "revolute" / "prismatic", limits in SI) in the
    folder "joints" of ``gui``; ``on_change(q)`` gets the joint values in SI when one moves."""

    def __init__(
        self,
        gui: Any,
        names: Sequence[str],
        kinds: Sequence[str],
        lower: np.ndarray,
        upper: np.ndarray,
        home: np.ndarray,
        on_change: Callable[[np.ndarray], None],
    ) -> None:
        self.to_si = np.where(np.array(kinds) == "revolute", np.pi / 180.0, 1.0)
        self._on_change, self._syncing, self._shown = on_change, False, np.array(home)
        self.sliders: list[Any] = []
        with gui.add_folder("joints"):
            for name, kind, lo, hi, f in zip(names, kinds, lower, upper, 1.0 / self.to_si):
                span = np.pi if kind == "revolute" else 1.0
                lo, hi = (lo if np.isfinite(lo) else -span), (hi if np.isfinite(hi) else span)
                unit, step = ("deg", 0.1) if kind == "revolute" else ("m", 0.001)
                sl = gui.add_slider(
                    f"{name} ({unit})", min=lo * f, max=hi * f, step=step,
                    initial_value=0.5 * (lo + hi) * f,
                )  # fmt: skip
                sl.on_update(from_page(self._changed, "slider move"))
                self.sliders.append(sl)
            gui.add_button("home").on_click(lambda _: on_change(np.array(home)))

    def _changed(self) -> None:
        if self._syncing:
            return
        values = [float(np.clip(s.value, s.min, s.max)) for s in self.sliders]
        try:
            self._on_change(np.array(values) * self.to_si)
        except KinchainError:
            self.show(self._shown)
            raise

    def show(self, q: np.ndarray) -> None:
        """Set the sliders to ``q`` (SI), clipped to their ranges, without calling back."""
        self._syncing, self._shown = True, q.copy()
        try:
            for s, v in zip(self.sliders, q / self.to_si):
                cast(Any, s).value = float(np.clip(v, s.min, s.max))
        finally:
            self._syncing = False

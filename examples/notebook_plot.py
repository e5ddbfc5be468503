"""kinchain in a notebook: show a robot, draw it into your own figure, compare two poses.

Run it as a script, or paste the cells (``# %%``) into Jupyter: there the last expression
of a cell is displayed, so ``robot`` shows its DH table and limits (``Robot._repr_html_``)
and ``fig`` shows the picture inline. ``kinchain.plot.draw_chain(robot, q, ax)`` draws into
any matplotlib 3-D axes you own (subplots, your own titles and views), without pyplot;
``kinchain.plot.draw_convergence`` does the same for IK errors. The script writes
notebook_plot.png into $KINCHAIN_OUT.
"""

# %% imports: no pyplot needed, figures are matplotlib.figure.Figure objects
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

import kinchain
from kinchain import plot

OUT = Path(os.environ.get("KINCHAIN_OUT", "."))

# %% the robot: in a notebook this cell shows its DH table as HTML
robot = kinchain.load("minibot7r")
print(repr(robot))  # a notebook cell ending in `robot` shows the same table as HTML

# %% home, and an IK answer for a pose away from home, side by side
target = robot.fk(np.deg2rad([20, -30, 40, 60, -20, 45, 10]))
res = robot.ik(target)
print(f"IK: {res.message} after {res.iterations} iterations")
print(f"manipulability at home {robot.manipulability(robot.home):.3g} (singular), "
      f"at the answer {robot.manipulability(res.q):.3g}")  # fmt: skip

fig = Figure(figsize=(11, 5.5))
plot.draw_chain(robot, robot.home, fig.add_subplot(1, 2, 1, projection="3d"), title="home")
ax = fig.add_subplot(1, 2, 2, projection="3d")
plot.draw_chain(robot, res.q, ax, target=target, title="IK answer, target dashed")
ax.view_init(elev=20, azim=-60)
fig  # noqa: B018  (a notebook displays the figure here)

# %% save it (a script has no inline display)
fig.savefig(OUT / "notebook_plot.png", dpi=100, bbox_inches="tight")
print(f"wrote {OUT / 'notebook_plot.png'}")

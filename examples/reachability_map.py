"""A reachability map of minibot-7R, coarse, saved as it goes and resumed after a stop.

``kinchain.reach.reachability_map`` solves, for each voxel centre within the robot's reach
ball, IK of evenly spread orientations (a super-Fibonacci spiral over SO(3)) and keeps the
fraction that is reached, each answer verified by FK. This script makes a coarse map
(0.2 m voxels x 8 orientations, a few seconds), stops it after two chunks as a Ctrl-C would,
resumes it from its checkpoint file (each finished chunk appended to it), checks that the
result equals an uninterrupted map, prints
the best voxels, and writes reachability_map.png (three slices through the first joint)
into $KINCHAIN_OUT. The command line does the same with
``kinchain reachability minibot7r --resolution 0.2 --orientations 8 -o map.npz --plot map.png``
(and ``--resume``, ``--scheduler ADDRESS`` for a Dask cluster).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

import kinchain
from kinchain import reach
from kinchain.plot import plot_reachability

OUT = Path(os.environ.get("KINCHAIN_OUT", "."))
RESOLUTION, ORIENTATIONS, CHUNK = 0.2, 8, 100


class Stop(Exception):
    """Stands for the Ctrl-C of a long run."""


def main() -> None:
    robot = kinchain.load("minibot7r")
    with tempfile.TemporaryDirectory() as tmp:
        saved = Path(tmp) / "map.partial"  # the command line's is OUTPUT.partial
        chunks = []

        def stop_after_two(rmap: reach.ReachabilityMap, voxels: int) -> None:
            chunks.append(voxels)
            if len(chunks) == 2:
                raise Stop

        try:
            reach.reachability_map(
                robot,
                RESOLUTION,
                ORIENTATIONS,
                chunk=CHUNK,
                checkpoint=saved,
                on_chunk=stop_after_two,
            )
        except Stop:
            pass
        part = reach.ReachabilityMap.load(saved)
        print(f"stopped: {int(part.done.sum())} of {len(part.centers)} voxels saved")
        rmap = reach.reachability_map(
            robot, RESOLUTION, ORIENTATIONS, chunk=CHUNK, resume=part, checkpoint=saved
        )
    whole = reach.reachability_map(robot, RESOLUTION, ORIENTATIONS, chunk=CHUNK)
    assert np.array_equal(rmap.reachability, whole.reachability), "resume changed the map"
    print(f"resumed: {len(rmap.centers)} voxels, equal to an uninterrupted run")
    print(f"mean reachability {rmap.reachability.mean():.3f}; the best voxels:")
    for v in np.argsort(-rmap.reachability, kind="stable")[:5]:
        x, y, z = rmap.centers[v]
        print(
            f"  ({x:+.1f}, {y:+.1f}, {z:+.1f}) m: {rmap.reachability[v]:.0%} of orientations,"
            f" best manipulability {rmap.manipulability[v]:.3f}"
        )
    print(f"wrote {plot_reachability(rmap, OUT / 'reachability_map.png')}")


if __name__ == "__main__":
    main()

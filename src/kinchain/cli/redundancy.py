"""``kinchain ik``'s redundancy options for 7-joint arms, read: ``--arm-angle PSI`` (S-R-S
arms) and ``--lock-joint K=VALUE`` (declared by :mod:`kinchain.cli.commands.ik`), as the
:class:`kinchain.ik.Redundancy` of the closed form (``--method analytic``: every branch is
printed)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import InputError
from ..ik import Redundancy
from ..robot import Robot
from .util import _angles


def flags(args: Any) -> list[str]:
    """The redundancy options given, as they are spelled on the command line."""
    given = (("--arm-angle", args.arm_angle), ("--lock-joint", args.lock_joint))
    return [flag for flag, v in given if v is not None]


def redundancy(robot: Robot, args: Any) -> Redundancy | None:
    """The Redundancy of ``--arm-angle`` or ``--lock-joint``, or None without them; an
    InputError on a robot that is not a 7-joint arm or for a malformed value."""
    given = flags(args)
    if not given:
        return None
    if robot.dof != 7:
        raise InputError(
            f"{given[0]} is the redundancy parameter of a 7-joint arm; robot {robot.name!r} has "
            f"{robot.dof} joints (its closed form, if any: --method analytic or --all)"
        )
    if args.arm_angle is not None:
        if not np.isfinite(args.arm_angle):
            raise InputError(f"--arm-angle must be a finite number, got {args.arm_angle}")
        return Redundancy.arm_angle(float(_angles([args.arm_angle], args.deg, "--arm-angle")[0]))
    key, sep, text = str(args.lock_joint).partition("=")
    key, text = key.strip(), text.strip()
    names = list(robot.joint_names)
    if not sep or not key or not text:
        raise InputError(
            f"--lock-joint takes K=VALUE (K: the joint's number 1-7 or its name, e.g. 1=0.5 or "
            f"{names[0]}=0.5), got {args.lock_joint!r}"
        )
    if key in names:
        k = names.index(key)
    elif key.isdigit() and 1 <= int(key) <= 7:
        k = int(key) - 1
    else:
        raise InputError(
            f"--lock-joint {args.lock_joint!r}: robot {robot.name!r} has no joint {key!r}; give "
            f"its number (1 to 7) or its name, one of {names}"
        )
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"--lock-joint {args.lock_joint!r}: {text!r} is not a number") from None
    if not np.isfinite(value):
        raise InputError(f"--lock-joint {args.lock_joint!r}: the value must be finite")
    return Redundancy.joint(k, float(_angles([value], args.deg, "--lock-joint")[0]))

"""``--hand``: free contacts, the gripper, the bundled Barrett-like hand, or a hand model file.

``--hand MODEL.xml|MODEL.urdf --fingertips NAME,NAME[,NAME] [--fingertip-radius R]`` loads
a :class:`~graspqp.hands.ModelHand`; a fingertip ``A+B`` groups two fingertips as one
virtual finger. Every problem is one line and exit 2 (:data:`EXIT_USAGE`): a model that does
not load, an unknown fingertip, fewer (or more) fingertips than ``--contacts``, MuJoCo
missing.
"""

from __future__ import annotations

import argparse
import warnings
from typing import Any

from ..errors import GraspQPWarning, HandModelError, HandsNotAvailable, InvalidInputError
from .exits import EXIT_USAGE, CommandError

__all__ = ["BUILT_IN_HANDS", "MODEL_SUFFIXES", "is_model_file", "load_hand", "parse_fingertips"]

#: The hands named on the command line (any other --hand is a model file).
BUILT_IN_HANDS = ("free", "gripper", "barrett")
MODEL_SUFFIXES = (".xml", ".mjcf", ".urdf")


def is_model_file(spec: str) -> bool:
    """Whether ``--hand`` names a model file (by its suffix)."""
    return spec.lower().endswith(MODEL_SUFFIXES)


def parse_fingertips(text: str) -> list[str | tuple[str, ...]]:
    """``"a+b,c"`` → [("a", "b"), "c"]: contacts separated by commas, a virtual finger's members by +."""
    contacts: list[str | tuple[str, ...]] = []
    for part in (piece.strip() for piece in text.split(",")):
        members = tuple(name.strip() for name in part.split("+") if name.strip())
        if not members:
            raise CommandError(f"--fingertips {text!r}: an empty fingertip name", EXIT_USAGE)
        contacts.append(members[0] if len(members) == 1 else members)
    return contacts


def _model_hand(args: argparse.Namespace, strict: bool) -> Any:
    from ..hands.model import ModelHand

    if not args.fingertips:
        raise CommandError(f"--hand {args.hand} needs --fingertips NAME,NAME[,NAME] (sites, geoms or bodies)", EXIT_USAGE)
    fingertips = parse_fingertips(args.fingertips)
    contacts = len(fingertips) if args.contacts is None else args.contacts
    if len(fingertips) < contacts:
        raise CommandError(f"--contacts {contacts} needs {contacts} fingertips, --fingertips gives {len(fingertips)}",
                           EXIT_USAGE)
    if len(fingertips) > contacts:
        raise CommandError(f"--fingertips gives {len(fingertips)} fingertips for --contacts {contacts}: give "
                           f"--contacts {len(fingertips)}, or group a virtual finger's fingertips with + (A+B,C)",
                           EXIT_USAGE)
    return ModelHand(args.hand, fingertips, args.fingertip_radius, strict=strict,
                     aperture_range="closing" if contacts == 2 else None)


def load_hand(args: argparse.Namespace, strict: bool = True) -> Any:
    """The hand of ``--hand`` (None for free contacts); sets ``args.contacts`` when it was not given.

    Raises:
        CommandError: exit 2, one line, for every problem named in the module docstring.
    """
    spec = args.hand
    if spec not in BUILT_IN_HANDS and not is_model_file(spec):
        raise CommandError(f"unknown --hand {spec!r}; choose free, gripper, barrett, or a model file "
                           f"({', '.join(MODEL_SUFFIXES)})", EXIT_USAGE)
    if spec in BUILT_IN_HANDS and (args.fingertips or args.fingertip_radius is not None):
        raise CommandError(f"--fingertips and --fingertip-radius go with --hand MODEL.xml|MODEL.urdf, not {spec}",
                           EXIT_USAGE)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", GraspQPWarning)
            hand = _load(args, strict)
    except (HandModelError, HandsNotAvailable) as error:
        raise CommandError(" ".join(str(error).split()), EXIT_USAGE) from None
    args.model_warnings = [str(w.message) for w in caught if issubclass(w.category, GraspQPWarning)]
    if args.contacts is None:
        args.contacts = 2 if hand is None else hand.contact_count
    return hand


def _load(args: argparse.Namespace, strict: bool) -> Any:
    if args.hand == "free":
        return None
    if args.hand == "gripper":
        if args.contacts not in (None, 2):
            raise CommandError(f"--hand gripper has two fingers: --contacts {args.contacts} needs --hand free "
                               "or --hand barrett", EXIT_USAGE)
        from ..hands import TwoFingerGripper

        try:
            return TwoFingerGripper(fingertip_radius=args.finger_radius)
        except InvalidInputError as error:
            raise CommandError(f"--hand gripper with --finger-radius {args.finger_radius:g}: {error}", EXIT_USAGE) from None
    if args.hand == "barrett":
        from ..hands.barrett import barrett_hand

        hand = barrett_hand(2 if args.contacts is None else args.contacts)
    else:
        hand = _model_hand(args, strict)
    args.finger_radius = hand.fingertip_radius  # the object's offset surface is the hand's
    return hand

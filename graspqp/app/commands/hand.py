"""``mesh-grasp hand check MODEL``: can graspqp use this hand?

Loads the hand (``barrett`` or an MJCF/URDF file with ``--fingertips``), lists its joints
(ranges, couplings), the bounds of its coordinates and which joint sets each, its
fingertips and collision bodies, and everything it cannot model as loud WARNING lines (the
hand is loaded with ``strict=False``: unsupported couplings are left out, and said so).
Then it refines ``--trials`` grasps on a sphere sized to the hand (the approximate law,
the hand's default limits) and reports whether one reaches an equilibrium grasp (converged,
force closure). A hand that cannot put its fingertips on the sphere is reported, with how
far each fingertip stayed, and the command exits 3.
"""

from __future__ import annotations

import argparse
from typing import Any, Sequence, TextIO

import numpy as np

from ...errors import InvalidInputError
from ..exits import EXIT_INPUT, EXIT_OK
from ..hand_loading import load_hand

__all__ = ["check_sphere", "describe_hand", "run"]


def describe_hand(hand: Any, out: TextIO) -> None:
    """The joints, couplings, bounds, fingertips and collision bodies of a model hand."""
    description = hand.description
    print(f"hand: {hand.describe()}", file=out)
    print(f"joints ({len(description.joints)}):", file=out)
    for joint in description.joints:
        limits = "unlimited" if joint.range is None else f"[{joint.range[0]:.4g}, {joint.range[1]:.4g}]"
        follows = "independent" if joint.driver == joint.name else (
            f"= {joint.offset:g} (fixed)" if not joint.driver else f"= {joint.offset:g} + {joint.ratio:g}·{joint.driver}")
        print(f"  {joint.name:<20} {joint.kind:<6} {limits:<22} {follows}", file=out)
    print(f"couplings: {', '.join(description.couplings) or 'none'}", file=out)
    print("coordinates (joint-limit rows; the wrist's 6 are unbounded):", file=out)
    for name, low, high, (low_by, high_by) in zip(description.coordinates, description.lower, description.upper,
                                                  description.bound_sources):
        # Name the joints behind a bound only when a coupled joint's range, not the coordinate's own, sets it.
        borrowed = {low_by, high_by} - {name}
        source = f"  (set by {low_by or '-'} / {high_by or '-'})" if borrowed else ""
        print(f"  {name:<20} [{low:.4g}, {high:.4g}]{source}", file=out)
    contacts = ["+".join(f"{point.name} (body {hand.model.body(point.body).name})" for point in group)
                for group in hand.fingertip_points()]
    print(f"fingertips (rho {hand.fingertip_radius:g} m): " + "; ".join(
        f"contact {i + 1}: {text}" for i, text in enumerate(contacts)), file=out)
    bodies = hand.bodies(hand.configuration(), include_fingertips=True)
    print(f"collision bodies ({len(bodies)}): " + ", ".join(
        f"{body.name} ({body.kind} {body.shape})" for body in bodies), file=out)
    for note in description.notes:
        print(f"note: {note}", file=out)


def _sphere_for(hand: Any) -> Any:
    """A sphere the hand can hold: the contacts' mean distance from their centroid along the
    closing path (a third of the way), less the fingertip radius (at least 1 cm)."""
    from ...surfaces import Sphere

    opened, closed = hand.closing_path
    theta = opened + 0.35 * (closed - opened)
    tips = hand.fingertips(np.concatenate([np.zeros(6), theta]))
    radius = float(np.mean(np.linalg.norm(tips - tips.mean(axis=0), axis=1))) - hand.fingertip_radius
    return Sphere(max(radius, 0.01), fingertip_radius=hand.fingertip_radius)


def check_sphere(hand: Any, trials: int, max_steps: int, seed: int, out: TextIO) -> bool:
    """Refine ``trials`` grasps on a sphere; True when one ends converged and in force closure."""
    from ...refinement import refine_batch
    from ...refinement.model_starts import hand_starts

    sphere = _sphere_for(hand)
    print(f"sphere test: {sphere.describe()}, {trials} trials, approximate law, {max_steps} steps", file=out)
    try:
        starts = hand_starts(sphere, hand, trials, seed)
    except InvalidInputError as error:
        print(f"FAILED: the hand cannot put every fingertip on the sphere ({error})", file=out)
        return False
    results = refine_batch(sphere, starts, "approximate", hand=hand, max_steps=max_steps, restarts=0)
    good = 0
    for index, result in enumerate(results):
        closed = result.closure is not None and bool(result.closure.is_force_closure)
        good += bool(result.converged and closed)
        gaps = sphere.signed_distance(hand.real_fingertips(result.configuration[-1]))
        binding = sorted({label for step in result.step_records.binding[-1:] for label in step})
        print(f"  trial {index}: {result.status}, {result.steps} steps, force closure {'yes' if closed else 'no'}, "
              f"real fingertip gaps (m) {np.array2string(gaps, precision=4)}, binding {', '.join(binding) or '-'}", file=out)
    if good:
        print(f"OK: {good} of {trials} trials reached an equilibrium grasp (converged, force closure)", file=out)
        return True
    print(f"FAILED: no trial reached an equilibrium grasp on the sphere ({trials} trials)", file=out)
    return False


def run(args: argparse.Namespace, argv: Sequence[str], out: TextIO, err: TextIO) -> int:
    """``mesh-grasp hand check``: see the module docstring."""
    args.finger_radius = 0.0  # set from the hand
    hand = load_hand(args, strict=False)
    if hand is None or not hasattr(hand, "description"):
        from ..exits import EXIT_USAGE, CommandError

        raise CommandError(f"hand check takes barrett or a model file, not {args.hand!r}", EXIT_USAGE)
    for warning in args.model_warnings:
        print(f"WARNING: {warning}", file=out)
        print(f"mesh-grasp: WARNING: {warning}", file=err)
    describe_hand(hand, out)
    if check_sphere(hand, args.trials, args.max_steps, args.seed, out):
        return EXIT_OK
    from ..exits import CommandError

    # The listing above says why; stderr gets the one line every failed command ends with.
    raise CommandError(f"hand check: {args.hand} reached no equilibrium grasp on the sphere "
                       f"({args.trials} trials, {args.max_steps} steps)", EXIT_INPUT)

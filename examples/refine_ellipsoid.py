"""Refine two free contacts on an ellipsoid with each null-space law (the paper's Experiment 1 setting).

Run: python examples/refine_ellipsoid.py
"""

import graspqp as gq

surface = gq.Ellipsoid([1.0, 2.0, 3.0])  # semi-axes in metres
start = surface.sample(2, rng=7)  # two random contacts on the surface

for law in ("exact", "approximate", "switching"):
    result = gq.refine(surface, start, law)
    force_error, moment_error = result.history[-1]
    print(
        f"{law:>11}: converged={result.converged} after {result.steps} steps, "
        f"|f| = {force_error:.1e}, |m|/L = {moment_error:.1e}, "
        f"force closure (soft, mu=0.5): {result.closure.is_force_closure}, eps = {result.quality.epsilon:.3f}"
    )
    print(f"{'':>13}contacts: {result.points.round(3).tolist()}")

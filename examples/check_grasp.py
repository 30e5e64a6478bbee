"""Force closure and Ferrari-Canny quality of given contacts (outward normals).

Run: python examples/check_grasp.py
"""

import numpy as np

import graspqp as gq

# Two antipodal contacts on a 5 cm sphere: never force closure with hard (point) contacts
# in 3-D (rank 5), force closure with soft contacts (Lemma 1).
points = np.array([[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]])
normals = points / 0.05
for contact in ("hard", "soft"):
    verdict = gq.force_closure(points, normals, mu=0.5, contact=contact)
    quality = gq.ferrari_canny(points, normals, mu=0.5, contact=contact)
    print(f"{contact}: force closure {verdict.is_force_closure} (rank {verdict.rank}, {verdict.status}), "
          f"eps = {quality.epsilon:.4f} ({quality.status})")

# Three hard contacts 120 degrees apart on the unit sphere's equator.
angles = np.radians([0.0, 120.0, 240.0])
equator = np.stack([np.cos(angles), np.sin(angles), np.zeros(3)], axis=1)
hard = gq.ClosureSettings(mu=0.5, contact="hard")
quality = gq.ferrari_canny(equator, equator, hard, characteristic_length=1.0)
print(f"three hard contacts at 120 deg: force closure {gq.force_closure(equator, equator, hard).is_force_closure}, "
      f"eps = {quality.epsilon:.4f}")

"""Force-closure LP backends, one module per solver (imported lazily by each backend).

============  ===============================================  ============  ==========
name          solver                                           module        µs / LP
============  ===============================================  ============  ==========
``daqp``      DAQP dual active set, ``daqp.solve`` LP mode      ``daqp``      40–65
``clarabel``  Clarabel interior point, set up once per size     ``clarabel``  250–320
``highspy``   HiGHS primal simplex via highspy, reused object   ``highspy``   320–400
``cvxpy``     cvxpy (DPP parameter W; its own LP solver)        ``cvxpy``     2,500–3,000
``scipy``     HiGHS via ``scipy.optimize.linprog``              ``scipy``     3,400–3,800
============  ===============================================  ============  ==========

(solver-only medians for 2-contact soft and 3-contact hard LPs, 8 edges, on the 2-core
development machine; ``benchmarks/perf_closure.py`` measures them and the whole check.)
The registry's LP fallback order (:data:`graspqp.solvers.registry.FALLBACK_ORDERS`) is also
the preference order: fastest first. No backend had an answer rejected by the re-check on
the benchmark grasps, so the default is the fastest, daqp.

Every LP backend answers x = (λ, t) and the multipliers of the M rows t − λᵢ ≤ 0, in the
solver's own sign convention (the re-check, :mod:`graspqp.optim.kkt`, fixes the sign).
"""

SOLVER_TOL = 1e-10
"""Tolerance the LP backends ask their solvers for (well below the re-check's 1e-7)."""

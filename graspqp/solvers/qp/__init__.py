"""QP backends, one module per solver interface (imported lazily by each backend).

* :mod:`.daqp`, :mod:`.osqp`, :mod:`.clarabel` — native APIs, set up once per problem
  structure and updated in place each step;
* :mod:`.qpsolvers` — any qpsolvers solver, rebuilt each call;
* :mod:`.cvxpy` — a DPP-parametrised cvxpy problem built once per structure.
"""

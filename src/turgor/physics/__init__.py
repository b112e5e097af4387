"""The model's laws, one small compiled function each.

Every function here is a scalar ``numba.njit`` function of distances, stretches and
parameters (SI units), callable from Python for tests and from the engine's loops. A
later GPU backend reuses them unchanged: nothing here knows about particles, arrays or
neighbour lists.
"""

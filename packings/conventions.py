"""The names a packing is made and counted by: jamming protocols and counting conventions.

A module of its own, free of heavy imports, so that the command line can offer
them as choices without loading the generator.
"""

__all__ = ["CONVENTIONS", "DEFAULT_LP_SOLVER", "DEFAULT_RADII", "LP_SOLVERS", "PROTOCOLS", "RADII"]

# slp: soft pre-jamming then sequential growth LPs; soft: the same from just above
# the soft jamming point; paper: the paper's feasibility LPs and step-halving compression
PROTOCOLS = ("slp", "soft", "paper")
# jammed: Nc = 2M - 1 (the jamming point); paper: Nc = 2M - 2 (weakest contact opened)
CONVENTIONS = ("jammed", "paper")
# HiGHS solvers of the growth LPs (packings.protocols.lp.LPSolver): ipm, IPX with crossover;
# hipo, HiPO without crossover (highspy-extras); simplex, dual simplex
LP_SOLVERS = ("ipm", "hipo", "simplex")
# the soft protocol is the one for large packings, where HiPO is 10 times faster
# than IPX (N = 65536); slp and paper keep IPX and with it their earlier packings
DEFAULT_LP_SOLVER = {"slp": "ipm", "soft": "hipo", "paper": "ipm"}
# radii of the random start: "uniform" in [0.5, 1] (the paper's) or "bidisperse", the
# 50:50 mixture of radii 1 and 1/1.4 of O'Hern et al. (PRE 68, 011306, 2003), the
# standard 3D jamming mixture (amorphous; phi_J ~ 0.64 there)
RADII = ("uniform", "bidisperse")
DEFAULT_RADII = {2: "uniform", 3: "bidisperse"}

"""Linear programs of the jamming protocols, solved with HiGHS through ``highspy``.

Both protocols pose LPs whose rows are the linearised non-overlap conditions of
near pairs, ``u_ij . (dr_j - dr_i) [- sigma_ij eps] >= sigma_ij - l_ij``: the
rows of the compatibility matrix (:func:`packings.compatibility.bond_rows`).

Solver choice: for a growth LP, HiGHS's interior-point solver IPX with crossover
is about ten times faster than its dual simplex from scratch and on a par with a
warm-started simplex (the benchmarks measure it), so it is the default
(``"ipm"``); crossover gives a vertex solution, whose active set (contacts) and
row duals (contact forces) the protocols read off. IPX solves its Newton systems
by preconditioned conjugate gradients, which grow slow on large growth LPs: a
first LP of the soft protocol took 17 s at N = 16384 and 538 s at N = 65536.
HiGHS's newer interior point HiPO (``"hipo"``, from the ``highspy-extras``
package) factorises them directly and took 7 s and 48 s. It runs without
crossover, which cost more than the interior point itself at N = 65536 (65 s) and
once, cleaning up an imprecise basis by simplex, 688 s at N = 16384; its solution
is interior (``LPSolution.vertex`` is False) and the caller reads the active set
off it by strict complementarity (:func:`packings.protocols.slp.growth_lp_step`).
HiGHS's presolve finds little to remove from a growth LP (every column is
bounded, every row has 2 to 5 non-zeros), so it is off for the interior points;
the simplex LPs of the paper protocol keep it. Those are feasibility LPs posed
again and again with a few more equalities, which :meth:`LPSolver.resolve`
solves from the last basis.
"""

from __future__ import annotations

import contextlib
import importlib.util
import os
import sys
import time
from dataclasses import dataclass

import highspy
import numpy as np
import scipy.sparse as sp

from ..conventions import LP_SOLVERS

__all__ = ["INF", "LPError", "LPSolution", "LPSolver"]

# HiGHS's ``solver`` option for each name of LP_SOLVERS: "ipm" names IPX
# explicitly, because with highspy-extras installed HiGHS's own "ipm" means
# HiPO, and the "ipm" protocols keep their results bit for bit
_HIGHS_SOLVER = {"ipm": "ipx", "hipo": "hipo", "simplex": "simplex"}
assert set(_HIGHS_SOLVER) == set(LP_SOLVERS)

INF = highspy.kHighsInf
_STATUS = {int(v): v for v in highspy.HighsBasisStatus.__members__.values()}
# A warm-started simplex may take this many times the iterations of the slowest
# solve from scratch so far (and at least _MIN_WARM_ITERATIONS) before it is
# started over. A count, not a time, so that a protocol's result does not depend
# on the machine's load.
_WARM_ITERATION_FACTOR = 3
_MIN_WARM_ITERATIONS = 1000
# Model statuses after which an LP is solved again (_retry): "Unknown" (the interior
# point stopped short of optimality) and "Solve error" (HiPO failed: seen once, on a
# growth LP of a soft packing of W = 45, D/W = 2, which simplex then solved)
_RETRIED = (highspy.HighsModelStatus.kUnknown, highspy.HighsModelStatus.kSolveError)


class LPError(RuntimeError):
    """HiGHS did not return an optimal solution; the message names its model status.

    Parameters
    ----------
    status : str
        HiGHS's model status ("Infeasible", "Unbounded", ...).
    context : str
        Which LP it was (named in the message).
    """

    def __init__(self, status: str, context: str = ""):
        self.status = status
        where = f" ({context})" if context else ""
        super().__init__(f"HiGHS could not solve the LP{where}: model status '{status}'")


@dataclass(frozen=True)
class LPSolution:
    """An optimal LP solution.

    Attributes
    ----------
    x : ndarray, shape (n_col,)
        Primal values.
    row_value : ndarray, shape (n_row,)
        ``A x``.
    row_dual : ndarray, shape (n_row,)
        Row duals; for the growth LP these are the contact forces.
    col_dual : ndarray, shape (n_col,)
        Column duals (reduced costs); non-zero where a bound limits the optimum.
    objective : float
    seconds : float
        Wall time of ``Highs.run``.
    iterations : int
        Simplex plus interior-point iterations.
    vertex : bool
        True for a basic (vertex) solution: simplex, or interior point with
        crossover. False for HiPO's interior solution, where the duals of
        inactive rows and the slacks of active ones are small but not zero.
    """

    x: np.ndarray
    row_value: np.ndarray
    row_dual: np.ndarray
    col_dual: np.ndarray
    objective: float
    seconds: float
    iterations: int
    vertex: bool = True


@contextlib.contextmanager
def _stdout_to_devnull():
    """Send file descriptor 1 to /dev/null (C++ code writes there, past Python's sys.stdout)."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:  # no file descriptor 1 (an embedded interpreter): nothing to silence
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def _new_highs():
    """A ``highspy.Highs`` instance without the banner it prints to stdout on creation
    (the first one per process), which no option can switch off before it exists."""
    with _stdout_to_devnull():
        return highspy.Highs()


class LPSolver:
    """A reusable HiGHS instance with the options every LP of a protocol shares.

    Parameters
    ----------
    solver : {"ipm", "hipo", "simplex"}
        ``"ipm"``: HiGHS's interior point IPX with crossover (vertex solutions);
        ``"hipo"``: its interior point HiPO without crossover (interior
        solutions; needs the ``highspy-extras`` package); ``"simplex"``: dual
        simplex. See the module docstring for the measurements behind them.
    threads : int
        HiGHS thread count, set explicitly so that runs are reproducible and do
        not oversubscribe the machine.
    feasibility_tol : float
        Primal and dual feasibility tolerance. The growth LPs converge to steps
        of 1e-12, so HiGHS's default of 1e-7 would be far too loose.
    presolve : bool, optional
        Run HiGHS's presolve; by default off for ``"ipm"`` and on for
        ``"simplex"`` (see the module docstring).
    """

    def __init__(
        self,
        *,
        solver: str = "ipm",
        threads: int = 1,
        feasibility_tol: float = 1e-10,
        presolve: bool | None = None,
    ):
        if solver not in LP_SOLVERS:
            raise ValueError(f"unknown LP solver {solver!r}; choose from {LP_SOLVERS}")
        if solver == "hipo" and importlib.util.find_spec("highspy_extras") is None:
            raise ImportError(
                "the 'hipo' LP solver needs the highspy-extras package "
                "(pip install highspy-extras), or use solver='ipm'"
            )
        self.solver = solver
        self._h = _new_highs()
        h = self._h
        h.setOptionValue("output_flag", False)
        h.setOptionValue("threads", int(threads))
        h.setOptionValue("solver", _HIGHS_SOLVER[solver])
        h.setOptionValue("run_crossover", "off" if solver == "hipo" else "on")
        if solver == "hipo":
            # its products dual x slack ~ the barrier parameter blur the active set
            # by the default gap of 1e-8: at N = 16384 seed 0 a contact of small
            # force was missed in 5 of 16 LPs. At 1e-12 the same 14 LPs as IPX's
            # vertices, exchanging the same contacts, for ~2 more iterations each
            h.setOptionValue("ipm_optimality_tolerance", 1e-12)
        if presolve is None:
            presolve = solver == "simplex"
        h.setOptionValue("presolve", "on" if presolve else "off")
        h.setOptionValue("primal_feasibility_tolerance", feasibility_tol)
        h.setOptionValue("dual_feasibility_tolerance", feasibility_tol)
        self.n_solved = 0
        self.seconds = 0.0
        self.n_restarted = 0  # warm starts abandoned for a solve from scratch
        self._cold_iterations = 0

    def _retry(self):
        """Re-solve an LP whose status is "Unknown" (the interior-point solver
        stopped short of optimality: seen without presolve on growth LPs whose
        bounds are ~1e-6 and right-hand sides ~1e-8) or "Solve error", first with
        presolve, then with dual simplex; the options are restored afterwards."""
        h = self._h
        _, presolve = h.getOptionValue("presolve")
        _, solver = h.getOptionValue("solver")
        status = highspy.HighsModelStatus.kUnknown
        try:
            for option, value in (("presolve", "on"), ("solver", "simplex")):
                h.setOptionValue(option, value)
                h.clearSolver()
                h.run()
                status = h.getModelStatus()
                if status not in _RETRIED:
                    break
        finally:
            h.setOptionValue("presolve", presolve)
            h.setOptionValue("solver", solver)
        return status

    def solve(
        self,
        A: sp.spmatrix,
        *,
        cost: np.ndarray,
        col_lower: np.ndarray,
        col_upper: np.ndarray,
        row_lower: np.ndarray,
        row_upper: np.ndarray,
        maximize: bool = False,
        context: str = "",
        start: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> LPSolution:
        """Solve ``opt cost.x`` subject to ``row_lower <= A x <= row_upper`` and column bounds.

        ``start``, optional, is a basis to start the simplex from: (column, row)
        statuses as :meth:`basis` returns them, for this LP's columns and rows.
        It need not be valid (HiGHS repairs an "alien" basis), so the basis of a
        similar earlier LP, mapped row by row, serves.

        Raises
        ------
        LPError
            If HiGHS reports any model status other than optimal (infeasible,
            unbounded, time or iteration limit, solver error).
        """
        A = sp.csc_matrix(A)
        n_row, n_col = A.shape
        lp = highspy.HighsLp()
        lp.num_col_ = n_col
        lp.num_row_ = n_row
        lp.sense_ = highspy.ObjSense.kMaximize if maximize else highspy.ObjSense.kMinimize
        lp.col_cost_ = np.asarray(cost, dtype=float)
        lp.col_lower_ = np.asarray(col_lower, dtype=float)
        lp.col_upper_ = np.asarray(col_upper, dtype=float)
        lp.row_lower_ = np.asarray(row_lower, dtype=float)
        lp.row_upper_ = np.asarray(row_upper, dtype=float)
        lp.a_matrix_.format_ = highspy.MatrixFormat.kColwise
        lp.a_matrix_.num_col_ = n_col
        lp.a_matrix_.num_row_ = n_row
        lp.a_matrix_.start_ = A.indptr.astype(np.int32)
        lp.a_matrix_.index_ = A.indices.astype(np.int32)
        lp.a_matrix_.value_ = A.data.astype(float)
        h = self._h
        h.clearModel()
        status = h.passModel(lp)
        if status == highspy.HighsStatus.kError:
            raise LPError("model rejected by passModel", context)
        if start is None:
            return self._run(context, cold=True)
        basis = highspy.HighsBasis()
        basis.col_status = [_STATUS[int(v)] for v in start[0]]
        basis.row_status = [_STATUS[int(v)] for v in start[1]]
        basis.alien = True
        h.setBasis(basis)
        # a repaired start can leave the simplex stalling (seen: ten minutes on an LP
        # solved from scratch in half a second); past a few cold solves' iterations,
        # start over
        limit = max(_MIN_WARM_ITERATIONS, _WARM_ITERATION_FACTOR * self._cold_iterations)
        _, no_limit = h.getOptionValue("simplex_iteration_limit")
        h.setOptionValue("simplex_iteration_limit", int(limit))
        try:
            solution = self._run(context, stop_on_limit=True)
        finally:
            h.setOptionValue("simplex_iteration_limit", no_limit)
        if solution is not None:
            return solution
        h.clearSolver()
        return self._run(context, cold=True)

    def basis(self) -> tuple[np.ndarray, np.ndarray]:
        """(column, row) basis statuses of the last solution, as integer arrays
        (``HighsBasisStatus`` values: 0 lower, 1 basic, 2 upper, 3 zero, 4 nonbasic)."""
        b = self._h.getBasis()
        return (
            np.array([int(v) for v in b.col_status], dtype=np.int8),
            np.array([int(v) for v in b.row_status], dtype=np.int8),
        )

    def resolve(self, rows, *, row_lower, row_upper, context: str = "") -> LPSolution:
        """Change the bounds of some rows of the last LP and solve it again.

        The solver starts from the previous basis (HiGHS keeps it when only
        bounds change), so an LP that differs from the last by a few rows takes
        a few simplex iterations instead of a solve from scratch.

        Parameters
        ----------
        rows : ndarray of int, shape (k,)
            Rows of the last LP passed to :meth:`solve`.
        row_lower, row_upper : ndarray, shape (k,)
            Their new bounds.
        context : str
            Named in an error.

        Raises
        ------
        LPError
            If HiGHS reports anything but optimal.
        """
        rows = np.asarray(rows, dtype=np.int32)
        h = self._h
        status = h.changeRowsBounds(
            len(rows), rows, np.asarray(row_lower, float), np.asarray(row_upper, float)
        )
        if status == highspy.HighsStatus.kError:
            raise LPError("row bounds rejected by changeRowsBounds", context)
        # the hot start is a simplex one, whichever solver found the last vertex
        _, solver = h.getOptionValue("solver")
        h.setOptionValue("solver", "simplex")
        try:
            return self._run(context)
        finally:
            h.setOptionValue("solver", solver)

    def _run(self, context: str, *, cold: bool = False, stop_on_limit: bool = False):
        h = self._h
        t0 = time.perf_counter()
        h.run()
        model_status = h.getModelStatus()
        if model_status in _RETRIED:
            model_status = self._retry()
        seconds = time.perf_counter() - t0
        self.n_solved += 1
        self.seconds += seconds
        info = h.getInfo()
        if cold:
            self._cold_iterations = max(self._cold_iterations, _iterations(info))
        if stop_on_limit and model_status == highspy.HighsModelStatus.kIterationLimit:
            self.n_restarted += 1
            return None
        if model_status != highspy.HighsModelStatus.kOptimal:
            raise LPError(h.modelStatusToString(model_status), context)
        sol = h.getSolution()
        return LPSolution(
            x=np.asarray(sol.col_value),
            row_value=np.asarray(sol.row_value),
            row_dual=np.asarray(sol.row_dual),
            col_dual=np.asarray(sol.col_dual),
            objective=float(info.objective_function_value),
            seconds=seconds,
            iterations=_iterations(info),
            # a retry by simplex (see _retry) leaves a vertex even for "hipo"
            vertex=info.basis_validity == 1,
        )


def _iterations(info) -> int:
    """Simplex plus interior-point iterations of the last run."""
    return int(info.simplex_iteration_count) + int(info.ipm_iteration_count)

"""The LP solver's warm starts: abandoned after an iteration count, never a time."""

import numpy as np
import pytest
import scipy.sparse as sp

from packings.protocols import lp as lp_module
from packings.protocols.lp import INF, LPSolver


def _lp(seed: int = 0, n: int = 40, m: int = 80):
    """A bounded, feasible LP whose optimum takes the simplex many iterations."""
    rng = np.random.default_rng(seed)
    A = sp.random(m, n, density=0.2, random_state=rng, format="csr") + sp.eye(m, n)
    x0 = rng.uniform(-0.5, 0.5, n)  # a feasible point
    return dict(
        A=A,
        cost=rng.standard_normal(n),
        col_lower=np.full(n, -1.0),
        col_upper=np.full(n, 1.0),
        row_lower=A @ x0 - rng.uniform(0.0, 1.0, m),
        row_upper=np.full(m, INF),
    )


def _limit(solver: LPSolver) -> int:
    return solver._h.getOptionValue("simplex_iteration_limit")[1]


def test_a_stalled_warm_start_is_started_over_after_an_iteration_count(monkeypatch):
    """With a limit of one iteration, a warm start from a wrong basis gives up and
    the LP is solved from scratch: the same optimum, one restart, the limit lifted."""
    problem = _lp()
    cold = LPSolver(solver="simplex")
    ref = cold.solve(**problem)
    assert ref.iterations > 1, "the test needs an LP the simplex does not solve at once"
    n_row, n_col = problem["A"].shape
    wrong = (np.zeros(n_col, np.int8), np.ones(n_row, np.int8))  # every column at its lower bound

    monkeypatch.setattr(lp_module, "_MIN_WARM_ITERATIONS", 1)
    monkeypatch.setattr(lp_module, "_WARM_ITERATION_FACTOR", 0)
    solver = LPSolver(solver="simplex")
    no_limit = _limit(solver)
    sol = solver.solve(**problem, start=wrong)
    assert solver.n_restarted == 1
    assert _limit(solver) == no_limit
    # one vertex of a generic LP: the same objective to the feasibility tolerance
    scale = np.abs(problem["cost"]).sum()
    assert sol.objective == pytest.approx(ref.objective, abs=1e-9 * scale)


def test_a_good_warm_start_is_kept():
    """The optimal basis of the same LP as a start: solved in no iterations, not restarted."""
    problem = _lp()
    solver = LPSolver(solver="simplex")
    ref = solver.solve(**problem)
    sol = solver.solve(**problem, start=solver.basis())
    assert solver.n_restarted == 0
    assert sol.iterations <= 1
    assert sol.objective == pytest.approx(ref.objective, abs=1e-12 * abs(ref.objective))


class _FailsOnce:
    """A HiGHS instance whose first solve reports ``status`` (everything else passes
    through): a failure of the interior point that a real LP cannot be made to show."""

    def __init__(self, highs, status):
        self._highs, self._status = highs, status

    def __getattr__(self, name):
        return getattr(self._highs, name)

    def getModelStatus(self):
        status, self._status = self._status, None
        return status if status is not None else self._highs.getModelStatus()


@pytest.mark.parametrize("status", ["kUnknown", "kSolveError"])
def test_an_unfinished_interior_point_is_solved_again(status):
    import highspy

    problem = _lp(seed=3)
    expected = LPSolver(solver="ipm").solve(**problem, context="reference").objective
    solver = LPSolver(solver="ipm")
    solver._h = _FailsOnce(solver._h, getattr(highspy.HighsModelStatus, status))
    solution = solver.solve(**problem, context="retried")
    assert solver._h._status is None, "the failure was never reported"
    # the same optimum, to the solvers' optimality tolerance (1e-7 relative by default)
    assert solution.objective == pytest.approx(expected, rel=1e-7)

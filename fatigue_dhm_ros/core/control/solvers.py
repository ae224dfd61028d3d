"""Dense QP back ends for the LQP.

One problem shape for all of them (``DenseQP``)::

    min ½ xᵀ H x + fᵀ x
    s.t.  lb ≤ x ≤ ub                (simple bounds, ±INF where free)
          A_eq x = b_eq
          c_lo ≤ C x ≤ c_up          (two-sided general rows, ±INF where one-sided)

The arrays are preallocated and filled in place by the controller every tick.

Back ends:
- ``daqp``  native ``daqp.solve`` (dual active set; exact to machine precision on this
  problem; warm start through the previous active set via ``dual_start``).
- ``osqp``  native OSQP, ``setup`` once with a fixed dense sparsity pattern, then
  ``update(Px, Ax, q, l, u)`` and ``warm_start`` every tick.
- anything else qpsolvers knows (``proxqp``, ``quadprog``, ``clarabel`` ...) through
  ``qpsolvers.solve_problem`` (rebuilds the solver each call; warm start where the
  qpsolvers back end supports ``initvals``).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

INF = 1.0e30


class DenseQP:
    """Preallocated dense QP of ``n`` variables, ``ne`` equalities and ``mi`` general rows."""

    def __init__(self, n: int, ne: int, mi: int):
        self.n, self.ne, self.mi = n, ne, mi
        self.H = np.zeros((n, n))
        self.f = np.zeros(n)
        self.A = np.zeros((ne + mi, n))         # [A_eq; C]
        self.A_eq = self.A[:ne]
        self.C = self.A[ne:]
        # bounds vector of length n + ne + mi: simple bounds, then rows
        self.upper = np.full(n + ne + mi, INF)
        self.lower = np.full(n + ne + mi, -INF)
        self.ub = self.upper[:n]
        self.lb = self.lower[:n]
        self.b_eq = self.upper[n:n + ne]        # equality rows: lower mirrors upper
        self.c_up = self.upper[n + ne:]
        self.c_lo = self.lower[n + ne:]

    def sync_equalities(self):
        self.lower[self.n:self.n + self.ne] = self.b_eq


def _as_slice(idx: np.ndarray):
    """``idx`` as a slice when it is a non-empty contiguous increasing range (views instead
    of gathers), else unchanged."""
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[-1] + 1)):
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


class SolveResult:
    """``x``, whether it is an optimum (``ok``), the back end's status and iterations, and
    ``duals``: the multipliers of [simple bounds; equalities; general rows] (the order of
    ``DenseQP.upper``), > 0 where the upper side is active, < 0 where the lower side is,
    0 where the constraint is inactive; None when the back end does not report them."""
    __slots__ = ("x", "ok", "status", "iterations", "duals")

    def __init__(self, x, ok, status, iterations=0, duals=None):
        self.x, self.ok, self.status, self.iterations = x, ok, status, iterations
        self.duals = duals


class DaqpSolver:
    """Native DAQP, with the previous optimal active set tried first.

    Every optimum is (re)computed from its active set 𝒜 by one KKT solve
    ``[H Eᵀ; E 0] [x; y] = [−f; e]`` (E: the equality rows and the active bound/row of
    each active inequality, e its bound). With ``warm_start`` the active set of the last
    solve is tried first: when its KKT point is primal feasible (within the tolerance)
    and every active inequality's multiplier has the right sign, the KKT conditions of
    the full QP hold, so it is the optimum (strictly convex QP) and DAQP is skipped.
    Otherwise DAQP solves (warm-started from the previous duals) and its active set
    gives the KKT point. The result is a function of the problem data and the optimal
    active set only, whichever path found the set.
    """

    name = "daqp"

    def __init__(self, qp: DenseQP, tolerance: float = 1e-9, warm_start: bool = True, **_):
        import daqp
        from scipy.linalg import lapack
        self._daqp = daqp
        self._gesv = lapack.dgesv
        self.qp = qp
        self.tol = tolerance
        self.warm_start = warm_start
        m = qp.n + qp.ne + qp.mi
        self.sense = np.zeros(m, dtype=np.int32)
        self.sense[qp.n:qp.n + qp.ne] = 5
        self._eq = np.arange(qp.n, qp.n + qp.ne)
        self._lam = None
        self._active = None          # the last optimal active set (see _active_set)
        self.fast_solves = 0

    def _active_set(self, rows, upper):
        """Precomputed index arrays and KKT buffers of one active set (rows sorted: simple
        bounds first, then the general rows, so the general rows are one block of E).

        ``K`` keeps the constant parts of ``[H Eᵀ; E 0]`` (unit entries of the active
        bounds, the zero block) between solves; only the H and general-row blocks are
        refreshed."""
        qp = self.qp
        n, k = qp.n, len(rows)
        bnd = np.nonzero(rows < n)[0]
        nb = len(bnd)
        gen_rows = _as_slice(rows[nb:] - n)
        ineq = (rows < n) | (rows >= n + qp.ne)
        K = np.zeros((n + k, n + k))
        K[n + bnd, rows[bnd]] = 1.0
        K[rows[bnd], n + bnd] = 1.0
        up_rows = np.nonzero(upper)[0]
        lo_rows = np.nonzero(~upper)[0]
        src_up, dst_up = _as_slice(rows[up_rows]), _as_slice(n + up_rows)
        src_lo, dst_lo = _as_slice(rows[lo_rows]), _as_slice(n + lo_rows)
        return {"rows": rows, "upper": upper, "gen": slice(n + nb, n + k), "gen_rows": gen_rows,
                "pos": np.nonzero(ineq & upper)[0] + n, "neg": np.nonzero(ineq & ~upper)[0] + n,
                "K": K, "KT": K.T, "Ktop_y": K[:n, n:], "rhs": np.empty(n + k),
                "z": np.empty(len(self.sense)), "terms": np.empty((3, n)),
                "src_up": src_up, "dst_up": dst_up, "src_lo": src_lo, "dst_lo": dst_lo}

    def _kkt(self, act):
        """KKT point x of the active set ``act`` (its multipliers in ``act["y"]``), or None
        when it is not optimal for the full QP (a row or bound violated by more than the
        tolerance, or an active inequality's multiplier of the wrong sign)."""
        qp = self.qp
        n = qp.n
        K, rhs, gen = act["K"], act["rhs"], act["gen"]
        K[:n, :n] = qp.H
        Ag = qp.A[act["gen_rows"]]
        K[gen, :n] = Ag
        K[:n, gen] = Ag.T
        np.negative(qp.f, out=rhs[:n])
        rhs[act["dst_up"]] = qp.upper[act["src_up"]]
        rhs[act["dst_lo"]] = qp.lower[act["src_lo"]]
        # K is symmetric: its C-ordered buffer is the Fortran-ordered K (LAPACK factorises
        # a copy, K stays for the residual below)
        _, _, sol, info = self._gesv(act["KT"], rhs)
        if info != 0:
            return None
        # multipliers: L = ½xᵀHx + fᵀx + yᵀ(Ex − e); an active upper side needs y ≥ 0,
        # an active lower side y ≤ 0; equality rows are free
        if len(act["pos"]) and sol[act["pos"]].min() < 0.0:
            return None
        if len(act["neg"]) and sol[act["neg"]].max() > 0.0:
            return None
        x = sol[:n]
        z = act["z"]                        # [x; A x] against [lower, upper]
        z[:n] = x
        np.dot(qp.A, x, out=z[n:])
        tol = self.tol
        if not ((z - qp.upper).max() <= tol and (qp.lower - z).max() <= tol):
            return None                     # also for NaN
        # stationarity H x + f + Eᵀy = 0 to rounding: guards against a numerically
        # singular K (linearly dependent active rows) that LU did not flag
        y = sol[n:]
        terms = act["terms"]                # rows: H x, f, H x + f + Eᵀy
        Hx, r = terms[0], terms[2]
        np.dot(qp.H, x, out=Hx)
        terms[1] = qp.f
        np.dot(act["Ktop_y"], y, out=r)
        r += Hx
        r += qp.f
        size = np.abs(terms).max(axis=1)
        if not size[2] <= 1e-8 * max(1.0, size[0], size[1]):
            return None
        act["y"] = y
        return x

    def _multipliers(self):
        """The multipliers of the last optimal active set, every constraint (0: inactive)."""
        act = self._active
        lam = np.zeros(len(self.sense))
        lam[act["rows"]] = act["y"]
        return lam

    def solve(self) -> SolveResult:
        qp = self.qp
        qp.sync_equalities()
        kw = {}
        if self.warm_start and self._active is not None:
            x = self._kkt(self._active)
            if x is not None:
                self.fast_solves += 1
                # (x: a view of the fresh solution array of this solve, not copied)
                return SolveResult(x, True, "daqp exit flag 1 (previous active set "
                                   "verified optimal by its KKT point)", 0, self._multipliers())
            kw["dual_start"] = self._multipliers()
        elif self.warm_start and self._lam is not None:
            kw["dual_start"] = self._lam
        x, _, flag, info = self._daqp.solve(qp.H, qp.f, qp.A, qp.upper, qp.lower, self.sense,
                                            primal_tol=self.tol, **kw)
        ok = flag >= 1 and np.all(np.isfinite(x))
        if not ok:
            self._lam = self._active = None
            return SolveResult(np.array(x), False, f"daqp exit flag {flag}",
                               info.get("iterations", 0))
        x = np.array(x)
        lam = np.array(info["lam"])
        rows = np.union1d(np.nonzero(lam)[0], self._eq)
        n = qp.n
        val = np.where(rows < n, x[np.minimum(rows, n - 1)],
                       qp.A[np.maximum(rows - n, 0)] @ x)
        upper = np.abs(val - qp.upper[rows]) <= np.abs(val - qp.lower[rows])
        act = self._active_set(rows, upper)
        xk = self._kkt(act)
        if xk is not None:
            x = xk
            self._active = act
            lam_x = self._multipliers()
        else:                   # degenerate active set: keep DAQP's point and duals
            self._active = None
            lam_x = lam
        self._lam = lam
        return SolveResult(x.copy(), True, f"daqp exit flag {flag}", info.get("iterations", 0), lam_x)


class OsqpSolver:
    """Native OSQP on a fixed dense pattern (setup once, update in place)."""

    name = "osqp"

    def __init__(self, qp: DenseQP, tolerance: float = 1e-6, warm_start: bool = True,
                 max_iter: int = 20000, polishing: bool = True, **_):
        import osqp
        self._osqp = osqp
        self.qp = qp
        self.tol = tolerance
        self.warm_start = warm_start
        self.max_iter = max_iter
        self.polishing = polishing
        n, m = qp.n, qp.ne + qp.mi
        # P: upper triangle, dense pattern, CSC column by column
        rows, cols = [], []
        for j in range(n):
            rows.extend(range(j + 1))
            cols.extend([j] * (j + 1))
        self._p_rows, self._p_cols = np.array(rows), np.array(cols)
        p_indptr = np.r_[0, np.cumsum(np.arange(1, n + 1))]
        self._P = sp.csc_matrix((np.ones(len(rows)), self._p_rows, p_indptr), shape=(n, n))
        # A_osqp = [A (dense m×n); I (n)], CSC: column j = rows 0..m-1 then row m+j
        a_rows = np.tile(np.r_[np.arange(m), 0], n)
        a_rows[m::m + 1] = m + np.arange(n)
        a_indptr = np.arange(0, (m + 1) * (n + 1), m + 1)
        self._Ablock = np.ones((m + 1, n))
        self._A = sp.csc_matrix((self._Ablock.ravel(order="F"), a_rows, a_indptr), shape=(m + n, n))
        self._l = np.empty(m + n)
        self._u = np.empty(m + n)
        self._solver = None
        self._x = None
        self._y = None

    def _fill(self):
        qp = self.qp
        qp.sync_equalities()
        n, m = qp.n, qp.ne + qp.mi
        self._Ablock[:m] = qp.A
        self._l[:m] = qp.lower[n:]
        self._u[:m] = qp.upper[n:]
        self._l[m:] = qp.lower[:n]
        self._u[m:] = qp.upper[:n]
        self._l[self._l <= -INF] = -np.inf
        self._u[self._u >= INF] = np.inf
        return qp.H[self._p_rows, self._p_cols], self._Ablock.ravel(order="F")

    def solve(self) -> SolveResult:
        qp = self.qp
        px, ax = self._fill()
        if self._solver is None:
            self._P.data[:] = px
            self._A.data[:] = ax
            s = self._osqp.OSQP()
            s.setup(P=self._P, q=qp.f.copy(), A=self._A, l=self._l.copy(), u=self._u.copy(),
                    eps_abs=self.tol, eps_rel=self.tol, max_iter=self.max_iter, polishing=self.polishing,
                    warm_starting=self.warm_start, verbose=False)
            self._solver = s
        else:
            self._solver.update(Px=px, Ax=ax, q=qp.f, l=self._l, u=self._u)
            if self.warm_start and self._x is not None:
                self._solver.warm_start(x=self._x, y=self._y)
        res = self._solver.solve(raise_error=False)
        status = str(res.info.status)
        ok = (res.x is not None and np.all(np.isfinite(res.x))
              and status.strip().lower() in ("solved", "solved inaccurate"))
        duals = None
        if ok:
            self._x, self._y = res.x.copy(), res.y.copy()
            m = qp.ne + qp.mi           # OSQP's rows [A; I] -> [bounds; A], the same signs
            duals = np.concatenate((res.y[m:], res.y[:m]))
        return SolveResult(np.array(res.x) if res.x is not None else None, ok,
                           f"osqp {status}", int(res.info.iter), duals)


class QpsolversSolver:
    """Any qpsolvers back end; the problem is converted to G x ≤ h, A x = b every call."""

    def __init__(self, qp: DenseQP, solver: str, tolerance: float = 1e-9, warm_start: bool = True, **_):
        import qpsolvers
        if solver not in qpsolvers.available_solvers:
            raise ValueError(f"QP solver '{solver}' is not available (have {qpsolvers.available_solvers})")
        self._qpsolvers = qpsolvers
        self.name = solver
        self.qp = qp
        self.tol = tolerance
        self.warm_start = warm_start
        self._x = None

    def _options(self):
        t = self.tol
        return {
            "proxqp": {"eps_abs": t, "eps_rel": 0.0},
            "osqp": {"eps_abs": t, "eps_rel": t, "polishing": True, "max_iter": 20000},
            "clarabel": {"tol_feas": t, "tol_gap_abs": t, "tol_gap_rel": t},
            "piqp": {"eps_abs": t, "eps_rel": t},
        }.get(self.name, {})

    def solve(self) -> SolveResult:
        qp = self.qp
        n = qp.n
        Gs, hs = [], []
        up = qp.c_up < INF
        lo = qp.c_lo > -INF
        Gs += [qp.C[up], -qp.C[lo]]
        hs += [qp.c_up[up], -qp.c_lo[lo]]
        eye = np.eye(n)
        bu = qp.ub < INF
        bl = qp.lb > -INF
        Gs += [eye[bu], -eye[bl]]
        hs += [qp.ub[bu], -qp.lb[bl]]
        problem = self._qpsolvers.Problem(qp.H, qp.f, np.vstack(Gs), np.concatenate(hs),
                                          qp.A_eq.copy(), qp.b_eq.copy())
        init = self._x if (self.warm_start and self._x is not None) else None
        try:
            sol = self._qpsolvers.solve_problem(problem, solver=self.name, initvals=init,
                                                **self._options())
        except Exception as exc:   # a back end raising is a failed solve, not a crash
            return SolveResult(None, False, f"{self.name} raised {exc!r}")
        ok = bool(sol.found) and sol.x is not None and np.all(np.isfinite(sol.x))
        duals = None
        if ok:
            self._x = sol.x.copy()
            if sol.z is not None and len(sol.z) == sum(len(h) for h in hs):
                # z ≥ 0 of the rows G x ≤ h stacked above: [C up; −C lo; I up; −I lo]
                duals = np.zeros(n + qp.ne + qp.mi)
                rows = (np.nonzero(up)[0] + n + qp.ne, np.nonzero(lo)[0] + n + qp.ne,
                        np.nonzero(bu)[0], np.nonzero(bl)[0])
                z = np.split(sol.z, np.cumsum([len(r) for r in rows])[:-1])
                for r, zr, sign in zip(rows, z, (1.0, -1.0, 1.0, -1.0)):
                    duals[r] += sign * zr
        return SolveResult(sol.x, ok, f"{self.name} found={sol.found}", duals=duals)


def make_solver(name: str, qp: DenseQP, interface: str = "native", **kw):
    """``name`` in daqp | osqp | any qpsolvers back end; ``interface`` native | qpsolvers."""
    if interface == "native" and name == "daqp":
        return DaqpSolver(qp, **kw)
    if interface == "native" and name == "osqp":
        return OsqpSolver(qp, **kw)
    return QpsolversSolver(qp, name, **kw)

"""The verifier and the floors from Python, against trajectories whose feasibility is known without
ocqs: jerk-limited profiles built here by hand, the same compressed in time, an acceleration jump, a
via point out of reach; and an achievable time from a linear program (scipy) on piecewise-constant
jerk, which no floor may exceed."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import ocqs

linprog = pytest.importorskip("scipy.optimize").linprog


def _jerk_pieces(jerks, durations, q0=0.0):
    """A 1-joint PPoly (breaks, coeffs) from constant-jerk phases starting at rest at q0."""
    breaks, coeffs = [0.0], []
    p, v, a = q0, 0.0, 0.0
    for j, h in zip(jerks, durations):
        coeffs.append([j / 6.0, a / 2.0, v, p])  # PPoly: highest power first
        p, v, a = p + v * h + a * h * h / 2 + j * h**3 / 6, v + a * h + j * h * h / 2, a + j * h
        breaks.append(breaks[-1] + h)
    return np.array(breaks), np.array(coeffs).T, (p, v, a)


def _s_curve(V, A, J, cruise):
    """Rest-to-rest 7-phase S-curve reaching V and A exactly, with `cruise` seconds at V."""
    ta, tv = A / J, V / A - A / J
    assert tv >= 0
    jerks = [J, 0, -J, 0, -J, 0, J]
    durs = [ta, tv, ta, cruise, ta, tv, ta]
    return _jerk_pieces(jerks, durs)


V, A, J = 1.0, 2.0, 8.0


def _task(via, **kw):
    via = np.asarray(via, dtype=float).reshape(-1, 1)
    return ocqs.Task(via_points=via, velocity=[V], acceleration=[A], jerk=[J], **kw)


def test_a_hand_built_s_curve_on_its_limits_verifies_with_ratio_one():
    b, c, (p, v, a) = _s_curve(V, A, J, cruise=0.7)
    traj = ocqs.Trajectory.from_ppoly([(b, c)])
    res = ocqs.verify(traj, _task([0.0, p]))
    assert res.ok, res
    for q in ("velocity", "acceleration", "jerk"):
        assert res.max_ratio[q] == pytest.approx(1.0, rel=1e-9)
    assert abs(v) < 1e-12 and abs(a) < 1e-12


@pytest.mark.parametrize("k", [1.1, 1.5, 3.0])
def test_compressed_by_k_the_ratios_are_k_k2_k3(k):
    b, c, (p, _, _) = _s_curve(V, A, J, cruise=0.7)
    # t -> t / k: the coefficient of (t - b)^m grows by k^m
    powers = np.array([3, 2, 1, 0])[:, None]
    fast = ocqs.Trajectory.from_ppoly([(b / k, c * k**powers)])
    res = ocqs.verify(fast, _task([0.0, p]))
    assert not res.ok
    assert res.max_ratio["velocity"] == pytest.approx(k, rel=1e-9)
    assert res.max_ratio["acceleration"] == pytest.approx(k**2, rel=1e-9)
    assert res.max_ratio["jerk"] == pytest.approx(k**3, rel=1e-9)
    assert {v.quantity for v in res.violations} >= {"velocity", "acceleration", "jerk"}
    assert all(v.joint == 0 for v in res.violations)


def test_an_acceleration_jump_is_an_infinite_jerk_violation():
    # constant acceleration 1 then -1: continuous velocity, acceleration jumps by 2 at t = 1
    b = np.array([0.0, 1.0, 2.0])
    c = np.array([[0.0, 0.0], [0.5, -0.5], [0.0, 1.0], [0.0, 0.5]])
    res = ocqs.verify(ocqs.Trajectory.from_ppoly([(b, c)]), _task([0.0, 1.0]))
    jumps = [v for v in res.violations if v.quantity == "jerk"]
    assert jumps and np.isinf(res.max_ratio["jerk"])
    assert jumps[0].time == pytest.approx(1.0)


def test_a_via_point_out_of_reach_is_named():
    b, c, (p, _, _) = _s_curve(V, A, J, cruise=0.7)
    traj = ocqs.Trajectory.from_ppoly([(b, c)])
    res = ocqs.verify(traj, _task([0.0, p + 0.2]))
    via = [v for v in res.violations if v.quantity == "via_point"]
    assert via and via[0].via_point == 1 and via[0].joint == 0


def _lp_trajectory(targets, T, n_steps=48, margin=0.995):
    """Piecewise-constant jerk on n_steps equal steps of T/n_steps; position `targets[m]` at step
    index `m` (dict), rest at both ends; |v| ≤ margin V at every step end and at the vertex-free
    midpoints, |a| ≤ A (exact: a is linear per step), |j| ≤ J. Returns PPoly pieces or None."""
    dt = T / n_steps
    # state x_k = (p, v, a), x_{k+1} = M x_k + g u_k
    M = np.array([[1, dt, dt * dt / 2], [0, 1, dt], [0, 0, 1]])
    g = np.array([dt**3 / 6, dt * dt / 2, dt])
    # x_k = sum_{i<k} M^{k-1-i} g u_i  (start at rest at 0)
    G = np.zeros((n_steps + 1, 3, n_steps))
    for k in range(1, n_steps + 1):
        G[k] = M @ G[k - 1]
        G[k][:, k - 1] += g
    # velocity at step midpoints: v_k + a_k dt/2 + u_k dt^2/8
    mid = np.array([G[k][1] + G[k][2] * dt / 2 for k in range(n_steps)])
    mid[np.arange(n_steps), np.arange(n_steps)] += dt * dt / 8
    rows, rhs = [], []
    for k in range(1, n_steps + 1):
        for r, lim in ((G[k][1], margin * V), (G[k][2], A)):
            rows += [r, -r]
            rhs += [lim, lim]
    for r in mid:
        rows += [r, -r]
        rhs += [margin * V, margin * V]
    eq = [G[m][0] for m in targets] + [G[n_steps][1], G[n_steps][2]]
    beq = list(targets.values()) + [0.0, 0.0]
    res = linprog(np.zeros(n_steps), A_ub=np.array(rows), b_ub=np.array(rhs), A_eq=np.array(eq),
                  b_eq=np.array(beq), bounds=[(-J, J)] * n_steps, method="highs")
    if res.status != 0:
        return None
    b, c, _ = _jerk_pieces(res.x, [dt] * n_steps)
    return b, c


def _lp_time(via, n_steps=48):
    """The least T (bisection) for which the LP finds a trajectory through `via` (turn at the middle
    index for three via points), verified by ocqs; an achievable time, so an upper value."""
    targets = {n_steps: via[-1]} if len(via) == 2 else {n_steps // 2: via[1], n_steps: via[2]}
    lo, hi = 0.1, 20.0
    assert _lp_trajectory(targets, hi, n_steps) is not None
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if _lp_trajectory(targets, mid, n_steps) is None:
            lo = mid
        else:
            hi = mid
    return hi, _lp_trajectory(targets, hi, n_steps)


@pytest.mark.parametrize("via", [[0.0, 2.0], [0.0, 0.3], [0.0, 1.5, 0.0]])
def test_no_floor_exceeds_an_lp_achievable_time(via):
    T, pieces = _lp_time(via)
    task = _task(via)
    # the LP's trajectory really is feasible (ocqs's verifier, exact extrema)
    res = ocqs.verify(ocqs.Trajectory.from_ppoly([pieces]), task)
    assert res.ok, res
    fl = ocqs.lower_bound(task)
    assert fl.velocity_acceleration <= fl.jerk
    assert fl.jerk <= T
    # and the relaxation is tight on these one-joint tasks: rest-to-rest runs are exact
    assert fl.jerk >= 0.97 * T   # measured: 2.750 vs 2.761, 1.064 vs 1.065, 4.260 vs 4.279 s


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-2.0, 2.0), min_size=2, max_size=8),
    st.floats(0.3, 3.0), st.floats(0.3, 3.0), st.floats(0.3, 3.0),
)
def test_floors_never_exceed_a_verified_strict_time(via, v, a, j):
    via = np.array(via)
    if np.min(np.abs(np.diff(via))) < 1e-3:
        return
    task = ocqs.Task(via_points=via[:, None] * [1.0, -0.5], velocity=[v, 2 * v], acceleration=[a, a],
                     jerk=[j, 0.5 * j])
    fl = ocqs.lower_bound(task)
    for path in ("unconstrained", "constrained"):
        res = ocqs.plan(task, method="strict", path=path)
        assert res.verification.ok, res.verification
        # the floors are certificates, rounded downward (docs/strict.md §2): no tolerance
        assert fl.jerk <= res.trajectory.duration
        assert fl.velocity_acceleration <= fl.jerk


def test_the_constrained_floor_by_hand_and_against_an_lp():
    # joint 1 moves 2 rad in the first segment only, joint 2 in the second only (V, A, J = 1, 2, 8):
    # the jerk floor sees one rest-to-rest move each (D/V + V/A + A/J = 2.75 s); with common via
    # instants each segment needs a move from rest to a cut at a free velocity: V/A = 0.5 s to reach
    # V (over 0.25 rad), then 1.75 rad at V: 2.25 s, twice
    task = ocqs.Task(via_points=[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]], velocity=[V, V],
                     acceleration=[A, A], jerk=[J, J])
    fl = ocqs.lower_bound(task)
    assert fl.jerk == pytest.approx(2.75, rel=1e-11)
    assert fl.constrained == pytest.approx(4.5, rel=1e-11)
    assert fl.constrained_cuts == (0, 1, 2)
    # an achievable constrained time: per joint the LP with the via point at the middle step
    # (both joints pass it at T/2), verified by ocqs on the constrained path
    n = 48
    lo, hi = 1.0, 20.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if _lp_trajectory({n // 2: 2.0, n: 2.0}, mid, n) is None:
            lo = mid
        else:
            hi = mid
    b0, c0 = _lp_trajectory({n // 2: 2.0, n: 2.0}, hi, n)
    b1, c1 = _lp_trajectory({n // 2: 0.0, n: 2.0}, hi, n)
    traj = ocqs.Trajectory.from_ppoly([(b0, c0), (b1, c1)], via_times=[[0, 0], [hi / 2, hi / 2], [hi, hi]])
    assert ocqs.verify(traj, task, path="constrained").ok
    assert fl.constrained <= hi
    res = ocqs.plan(task, method="strict", path="constrained")
    assert res.verification.ok
    assert fl.constrained <= res.duration
    assert res.gap == pytest.approx(fl.gap(res.duration, "constrained"))


@settings(max_examples=30, deadline=None)
@given(
    st.lists(st.tuples(st.floats(-2.0, 2.0), st.floats(-2.0, 2.0)), min_size=2, max_size=7),
    st.floats(0.3, 3.0), st.floats(0.3, 3.0), st.floats(0.3, 3.0),
)
def test_the_constrained_floor_never_exceeds_a_verified_constrained_time(via, v, a, j):
    via = np.array(via)
    if np.min(np.abs(np.diff(via, axis=0))) < 1e-3:
        return
    task = ocqs.Task(via_points=via, velocity=[v, 2 * v], acceleration=[a, 0.7 * a], jerk=[j, 0.5 * j])
    fl = ocqs.lower_bound(task)
    assert fl.constrained >= fl.jerk
    res = ocqs.plan(task, method="strict", path="constrained")
    assert res.verification.ok, res.verification
    assert fl.constrained <= res.duration


def test_the_paper_case_floors():
    fl = ocqs.lower_bound(ocqs.examples.puma600())
    assert fl.velocity_acceleration == pytest.approx(11.253, abs=5e-4)  # the exact figure
    assert int(np.argmax(fl.per_joint["velocity_acceleration"])) == 3    # joint 4 binds
    assert fl.velocity_acceleration < fl.jerk


def test_floor_and_gap_are_the_engines_per_path_mode():
    task = ocqs.examples.puma600()
    fl = ocqs.lower_bound(task)
    joint = max(fl.velocity_acceleration, fl.jerk)
    assert fl.floor() == fl.floor("unconstrained") == joint
    assert fl.floor("constrained") == max(joint, fl.constrained) > joint
    for path in ("unconstrained", "constrained"):
        assert fl.gap(fl.floor(path), path) == 0.0
        assert fl.gap(1.25 * fl.floor(path), path) == pytest.approx(25.0, rel=1e-12)
    with pytest.raises(ocqs.TaskError, match="path"):
        fl.floor("sideways")

"""Small external solvers for the tests of reports.external (module:function targets)."""

import numpy as np


def sph_scheme(*, problem, initial, t_end, resolution):
    """A user's SPH scheme written on the public API: density-energy SPH, as ours runs it."""
    from reports.runners.sph import build_simulation, scheme_for

    sim = build_simulation(problem, initial, scheme_for(problem, "density-energy",
                                                        "cubic-spline"))
    status = sim.initialise()
    if status == "ok":
        status = sim.run(t_end).status
    sim.finalise()
    return {"positions": sim.positions(), "velocities": sim.velocities(),
            "density": sim.rho, "internal_energy": sim.internal_energy(),
            "pressure": sim.pressure, "masses": sim.mass, "h": sim.h, "time": sim.time,
            "status": status, "steps": sim.steps, "info": {"name": "wrapped ours"}}


def oracle_scheme(*, problem, initial, t_end, resolution):
    """Returns the exact solution at the initial positions: every error is zero."""
    ref = problem.reference()(initial.positions, t_end)
    vel = np.zeros_like(initial.positions)
    vel[:, 0] = ref.velocity
    return {"positions": initial.positions, "velocities": vel, "density": ref.density,
            "internal_energy": ref.internal_energy, "pressure": ref.pressure,
            "time": t_end}


def bad_scheme(*, problem, initial, t_end, resolution):
    """Breaks the contract: a density of the wrong length."""
    return {"positions": initial.positions, "velocities": initial.velocities,
            "density": np.ones(initial.n + 1), "internal_energy": initial.internal_energy,
            "time": t_end}


def elliptic_solver(grid, *, tol, stop, maxiter):
    """A user's solver: conjugate gradients through the public solve()."""
    from solvers.elliptic import solve

    res = solve(grid, "cg", tol=tol, stop=stop, maxiter=maxiter)
    return {"u": res.u, "iterations": res.iterations, "converged": res.converged,
            "stop_reason": res.stop_reason}


def array_solver(grid, *, tol, stop, maxiter):
    """Returns the bare array (the other form of the contract)."""
    from solvers.elliptic import solve

    return solve(grid, "multigrid", tol=tol, stop=stop).u

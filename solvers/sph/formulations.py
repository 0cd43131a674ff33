"""The SPH formulations, as one generalised scheme with per-formulation data.

All four follow Hopkins (2013, eq. 7-12) with particle weights ``x_i`` and
the smoothed quantity ``y_i = sum_j x_j W(r_ij, h_i)`` (volume element
``x_i / y_i``), with ``h`` fixed by the mass-density condition
``rho_i h_i^dim = m_i eta^dim``:

    m_i dv_i/dt = - sum_j x_i x_j [ P_i/y_i^2 f_ij grad_i W_ij(h_i)
                                   + P_j/y_j^2 f_ji grad_i W_ij(h_j) ]
    dU_i/dt     =   x_i P_i/y_i^2 sum_j x_j f_ij v_ij . grad_i W_ij(h_i)
    f_ij        =   1 - c_i m_j / x_j,
    c_i         =   (h_i / (dim rho_i)) (dy_i/dh_i) * f_i,
    f_i         =   [1 + (h_i / (dim rho_i)) (d rho_i/dh_i)]^-1.

``U_i`` is the particle's thermal energy. With ``x = m`` (``y = rho``) this
is exactly the GADGET-2 grad-h equation of motion (c_i = 1 - f_i, so
f_ij = f_i). The table of weights:

======================  ========  =======  ==============  ===============
formulation             smooths   evolves  x_i             P_i
======================  ========  =======  ==============  ===============
density-energy          mass      energy   m_i             (g-1) rho_i u_i
density-entropy         mass      entropy  m_i             A_i rho_i^g
pressure-entropy        pressure  entropy  m_i A_i^(1/g)   y_i^g
pressure-energy         pressure  energy   (g-1) m_i u_i   y_i
======================  ========  =======  ==============  ===============

The two columns *smooths* and *evolves* are the whole registry entry: the
compiled functions below take them as two booleans (``smooth_pressure``,
``evolve_entropy``) and every branch derives from them. Smoothing "mass"
means ``y = rho`` (weights ``x = m``); smoothing "pressure" means weights
built from the evolved variable so that ``y`` is a pressure-like sum.
Evolving "energy" means the state variable ``e`` is the specific internal
energy ``u``; "entropy" means it is the entropy function ``A`` with
``P = A rho^g``.

The momentum equation and dU/dt above conserve total energy exactly for any
weights (the property tests check this to round-off), which is how a wrong
grad-h term shows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from solvers.sph.parallel import over_ranges

SMOOTHED = ("mass", "pressure")
EVOLVED = ("energy", "entropy")


@dataclass(frozen=True)
class Formulation:
    """Registry entry of an SPH formulation: one cell of the 2x2 table.

    Parameters
    ----------
    name : str
        Public name (key of ``FORMULATIONS``).
    smooths : {"mass", "pressure"}
        What the kernel sum ``y`` smooths: the mass (``y = rho``) or a
        pressure-like quantity (weights from the evolved variable).
    evolves : {"energy", "entropy"}
        The evolved thermodynamic variable: specific internal energy ``u``
        or the entropy function ``A``.
    reference : str
        Where the equations come from.
    """

    name: str
    smooths: str
    evolves: str
    reference: str

    def __post_init__(self) -> None:
        if self.smooths not in SMOOTHED:
            raise ValueError(f"smooths must be one of {SMOOTHED}, got {self.smooths!r}")
        if self.evolves not in EVOLVED:
            raise ValueError(f"evolves must be one of {EVOLVED}, got {self.evolves!r}")

    @property
    def smooths_pressure(self) -> bool:
        """Whether ``y`` is a pressure-like sum (the compiled ``smooth_pressure``)."""
        return self.smooths == "pressure"

    @property
    def evolves_entropy(self) -> bool:
        """Whether the state variable is ``A`` (the compiled ``evolve_entropy``)."""
        return self.evolves == "entropy"

    @property
    def density_based(self) -> bool:
        """Whether the weights are the masses, so ``y = rho``."""
        return not self.smooths_pressure

    @property
    def weights_depend_on_evolved_variable(self) -> bool:
        """Whether the weights ``x_i`` are built from the evolved variable."""
        return self.smooths_pressure

    @property
    def resmooths_at_start(self) -> bool:
        """Whether the first density pass must be repeated at initialisation.

        The initial data give u, and A needs the density; the first pass
        forms the weights from u. They are right when the weights do not
        depend on the evolved variable, or when that variable is u itself;
        otherwise they must be formed again from A and ``y`` re-smoothed.
        """
        return self.weights_depend_on_evolved_variable and self.evolves_entropy

    @property
    def entropy_from_true_density(self) -> bool:
        """Whether the initial A takes the problem's true density (pressure-entropy).

        The weights x = m A^(1/g) make y = sum_j x_j W a smoothed P^(1/g)
        only if A_j = P_j / rho_j^g holds with the *true* density: with A
        from the smoothed density the kernel error at a contact enters the
        weights and the pressure (up to 37 % at the square's edges).
        """
        return self.smooths_pressure and self.evolves_entropy

    @property
    def entropy_rate_uses_rho_bar(self) -> bool:
        """Whether dA/dt divides by the entropy-weighted density rho_bar = y / A^(1/g).

        Pressure-entropy's u = A rho_bar^(g-1) / (g-1) (``specific_energy``),
        so heating du gives dA = (g-1) rho_bar^(1-g) du, not rho's.
        """
        return self.smooths_pressure and self.evolves_entropy

    @property
    def flags(self) -> tuple[bool, bool]:
        """``(smooth_pressure, evolve_entropy)`` as the compiled loops take them."""
        return self.smooths_pressure, self.evolves_entropy


FORMULATIONS: dict[str, Formulation] = {
    f.name: f
    for f in (
        Formulation("density-energy", "mass", "energy",
                    "Price (2012) grad-h density-energy SPH"),
        Formulation("density-entropy", "mass", "entropy",
                    "Springel & Hernquist (2002), GADGET-2 eq. 7-8"),
        Formulation("pressure-entropy", "pressure", "entropy",
                    "Hopkins (2013) pressure-entropy SPH"),
        Formulation("pressure-energy", "pressure", "energy",
                    "Hopkins (2013); Saitoh & Makino (2013) DISPH"),
    )
}


def get_formulation(name: str) -> Formulation:
    """Return the registry entry of the formulation called ``name``.

    Raises
    ------
    ValueError
        If ``name`` is not a registered formulation; the message lists them.
    """
    try:
        return FORMULATIONS[name]
    except (KeyError, TypeError):
        raise ValueError(
            f"unknown formulation {name!r}; known formulations: {', '.join(FORMULATIONS)}"
        ) from None


# The compiled functions take the two table columns as runtime booleans, so
# one specialisation serves every formulation.


@njit(cache=True)
def weight(smooth_pressure, evolve_entropy, gamma, mass, e) -> float:
    """The particle weight x_i from its evolved variable e (u or A)."""
    if smooth_pressure:
        if evolve_entropy:
            return mass * max(e, 0.0) ** (1.0 / gamma)
        return (gamma - 1.0) * mass * e
    return mass


def particle_weights(smooth_pressure, evolve_entropy, gamma, mass, e, xw) -> None:
    """Fill the weights ``x_i`` from the evolved variable ``e`` (u or A)."""
    over_ranges(_particle_weights, mass.shape[0], smooth_pressure, evolve_entropy, gamma,
                mass, e, xw)


@njit(cache=True, nogil=True)
def _particle_weights(smooth_pressure, evolve_entropy, gamma, mass, e, xw, start,
                      stop) -> None:
    for i in range(start, stop):
        xw[i] = weight(smooth_pressure, evolve_entropy, gamma, mass[i], e[i])


@njit(cache=True)
def thermo_state(smooth_pressure, evolve_entropy, gamma, dim, e, h, rho, drho_dh, y,
                 dy_dh) -> tuple[float, float, float, float, float]:
    """(pressure, P/y^2, c_corr, f_gradh, sound speed) of one particle.

    Frozen boundary particles enter with ``drho_dh = dy_dh = 0``, so their
    grad-h factors are the uniform-lattice values f = 1, c = 0.
    """
    f = 1.0 / (1.0 + h * drho_dh / (dim * rho))
    c = h * dy_dh / (dim * rho) * f
    if smooth_pressure:
        p = max(y, 0.0) ** gamma if evolve_entropy else y
    elif evolve_entropy:
        p = e * rho ** gamma
    else:
        p = (gamma - 1.0) * rho * e
    q = p / (y * y) if y > 0.0 else 0.0
    return p, q, c, f, np.sqrt(gamma * max(p, 0.0) / rho)


@njit(cache=True)
def specific_energy(smooth_pressure, evolve_entropy, gamma, e, rho, y) -> float:
    """u = U / m implied by one particle's state."""
    if evolve_entropy:
        if smooth_pressure:  # u = P / ((g-1) rho), P = y^g, rho = y / A^(1/g)
            return (max(e, 0.0) ** (1.0 / gamma) * max(y, 0.0) ** (gamma - 1.0)
                    / (gamma - 1.0))
        return e * rho ** (gamma - 1.0) / (gamma - 1.0)
    return e


@njit(cache=True)
def specific_internal_energy(smooth_pressure, evolve_entropy, gamma, e, rho, y, out) -> None:
    """u_i = U_i / m_i implied by each formulation's state."""
    for i in range(e.shape[0]):
        out[i] = specific_energy(smooth_pressure, evolve_entropy, gamma, e[i], rho[i], y[i])


@njit(cache=True)
def evolved_from_internal_energy(evolve_entropy, gamma, u, rho, out) -> None:
    """Initial evolved variable from u: A = (g-1) u / rho^(g-1) when evolving entropy."""
    for i in range(u.shape[0]):
        if evolve_entropy:
            out[i] = (gamma - 1.0) * u[i] / rho[i] ** (gamma - 1.0)
        else:
            out[i] = u[i]


@njit(cache=True)
def rates_of(evolve_entropy, gamma, mass, rho, du_thermo, du_visc) -> tuple[float, float]:
    """(d e/dt, du/dt) of one particle from its thermal-energy rates.

    ``du_thermo`` and ``du_visc`` are dU/dt (not specific): the reversible
    part and the dissipative part (viscosity, conduction). Entropy
    formulations change A only through dissipation:
    dA/dt = (g-1) rho^(1-g) du_visc/dt / m (GADGET-2 eq. 10), with ``rho`` the
    density of the formulation's own u(A): rho for density-entropy, rho_bar =
    y / A^(1/g) for pressure-entropy (``Formulation.entropy_rate_uses_rho_bar``).
    """
    du = (du_thermo + du_visc) / mass
    if evolve_entropy:
        return (gamma - 1.0) * rho ** (1.0 - gamma) * du_visc / mass, du
    return du, du


def entropy_rate_density(gamma, y, e, rho, out) -> np.ndarray:
    """Pressure-entropy's rho_bar = y / A^(1/g) into ``out``; returns ``out``.

    A cold particle (A = 0, or not finite) has y / A^(1/g) = 0/0; its limit
    for a locally uniform A is rho, which it takes (a pressureless collision
    heats from A = 0).
    """
    over_ranges(_entropy_rate_density, out.shape[0], gamma, y, e, rho, out)
    return out


@njit(cache=True, nogil=True)
def _entropy_rate_density(gamma, y, e, rho, out, start, stop) -> None:
    inv = 1.0 / gamma
    for i in range(start, stop):
        out[i] = y[i] / e[i] ** inv if e[i] > 0.0 else rho[i]

"""The frozen SPH scheme configuration."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from solvers.sph.formulations import FORMULATIONS, Formulation, get_formulation
from solvers.sph.kernels import KERNELS, Kernel, get_kernel

# Unit-sphere volumes in 1, 2, 3 dimensions (for neighbour number <-> eta).
_UNIT_BALL = {1: 2.0, 2: math.pi, 3: 4.0 * math.pi / 3.0}


CONDUCTIVITY_SIGNALS = ("pressure", "velocity")
"""Signal velocities of the artificial conductivity (``SchemeConfig.conductivity_signal``)."""


@dataclass(frozen=True)
class SchemeConfig:
    """An SPH scheme: what to evolve and how.

    This is the one place where the formulation and kernel names are
    validated; :attr:`formulation_spec` and :attr:`kernel_spec` give the
    registry entries to everything downstream, which does not check again.

    Parameters
    ----------
    formulation : str
        A key of ``solvers.sph.formulations.FORMULATIONS``.
    kernel : str
        A key of ``solvers.sph.kernels.KERNELS``.
    eta : float or None
        h = eta (m/rho)^(1/dim); None takes the kernel's ``default_eta``.
    n_neighbours : float or None
        Alternative to eta: the mean number of particles inside the kernel
        support, N = V_dim (support * eta)^dim. Give at most one of the two.
    viscosity : bool
        Signal-velocity artificial viscosity on/off.
    alpha, beta : float
        Viscosity strength and signal-velocity coefficient (v_sig = c_i + c_j - beta w_ij).
    balsara : bool or None
        Balsara shear limiter; None means on in 2-d and 3-d when viscosity is on.
        It needs curl v, so it is refused in 1-d.
    courant : float
        dt = courant * min_i h_i / v_sig,i (h in this package's convention, q = r/h).
    h_tolerance : float
        Relative tolerance of the smoothing-length iteration.
    h_max_iterations : int
    skin : float
        Relative Verlet skin of the pair list.
    conductivity : bool
        Artificial conductivity (Price 2008); density formulations only.
    alpha_u : float
        Conductivity strength: the constant, or the ceiling of the switch.
    conductivity_switch : bool
        With conductivity: each particle's strength follows the Price (2008)
        switch in [0, alpha_u] (:mod:`solvers.sph.conductivity`); False keeps
        the constant alpha_u everywhere.
    conductivity_signal : {"pressure", "velocity"}
        The conduction signal velocity: ``"pressure"``, sqrt(|P_i - P_j| /
        rho_bar_ij) (Price 2008: it acts on pressure blips at contacts, and
        along any pressure gradient, hydrostatic ones included), or
        ``"velocity"``, |v_ij . r_ij| / r_ij (Wadsley, Veeravalli & Couchman
        2008; Price 2012: none in a fluid at rest, whatever its pressure
        profile). ``CONDUCTIVITY_SIGNALS`` lists them.
    block_steps : solvers.sph.block_steps.BlockSteps or None
        Individual power-of-two time steps with their options; None (the
        default) is the global step, cheaper when the steps are nearly equal.
    """

    formulation: str = "density-energy"
    kernel: str = "cubic-spline"
    eta: float | None = None
    n_neighbours: float | None = None
    viscosity: bool = True
    alpha: float = 1.0
    beta: float = 3.0
    balsara: bool | None = None
    courant: float = 0.3
    h_tolerance: float = 1e-6
    h_max_iterations: int = 60
    skin: float = 0.2
    conductivity: bool = False
    alpha_u: float = 1.0
    conductivity_switch: bool = True
    conductivity_signal: str = "pressure"
    block_steps: object | None = None

    def __post_init__(self) -> None:
        get_formulation(self.formulation)  # raise ValueError naming the known ones
        get_kernel(self.kernel)
        if self.eta is not None and self.n_neighbours is not None:
            raise ValueError("give eta or n_neighbours, not both")
        if self.eta is not None and not (0.5 <= self.eta <= 4.0):
            raise ValueError(f"eta must be in [0.5, 4], got {self.eta}")
        if self.n_neighbours is not None and not self.n_neighbours > 1:
            raise ValueError(f"n_neighbours must be > 1, got {self.n_neighbours}")
        if self.conductivity_signal not in CONDUCTIVITY_SIGNALS:
            raise ValueError(f"unknown conductivity_signal {self.conductivity_signal!r}; "
                             f"allowed: {', '.join(CONDUCTIVITY_SIGNALS)}")
        if self.conductivity and not self.formulation_spec.density_based:
            raise ValueError("artificial conductivity is an option for the density "
                             "formulations (density-energy, density-entropy) only")
        for name, lo, hi in (("alpha", 0.0, 10.0), ("beta", 0.0, 10.0),
                             ("alpha_u", 0.0, 10.0),
                             ("courant", 1e-4, 1.0), ("skin", 0.0, 1.0)):
            v = getattr(self, name)
            if not (lo <= v <= hi):
                raise ValueError(f"{name} must be in [{lo}, {hi}], got {v}")
        if not (0 < self.h_tolerance < 1e-2):
            raise ValueError(f"h_tolerance must be in (0, 1e-2), got {self.h_tolerance}")
        if self.h_max_iterations < 5:
            raise ValueError("h_max_iterations must be >= 5")
        if self.block_steps is not None:
            from solvers.sph.block_steps import BlockSteps

            if not isinstance(self.block_steps, BlockSteps):
                raise ValueError(f"block_steps must be a BlockSteps or None; got "
                                 f"{self.block_steps!r}")

    @property
    def formulation_spec(self) -> Formulation:
        """The registry entry of :attr:`formulation` (validated at construction)."""
        return FORMULATIONS[self.formulation]

    @property
    def kernel_spec(self) -> Kernel:
        """The registry entry of :attr:`kernel` (validated at construction)."""
        return KERNELS[self.kernel]

    def resolved_eta(self, dim: int) -> float:
        """The eta in force for this dimension."""
        if self.n_neighbours is not None:
            support = self.kernel_spec.support
            return (self.n_neighbours / _UNIT_BALL[dim]) ** (1.0 / dim) / support
        return self.eta if self.eta is not None else self.kernel_spec.default_eta

    def neighbour_number(self, dim: int) -> float:
        """Mean number of particles inside the support for this eta."""
        support = self.kernel_spec.support
        return _UNIT_BALL[dim] * (support * self.resolved_eta(dim)) ** dim

    def uses_balsara(self, dim: int) -> bool:
        """Whether the Balsara switch is on (validated against dim)."""
        if self.balsara and dim == 1:
            raise ValueError("the Balsara switch needs curl v: available in 2-d and 3-d only")
        if self.balsara is None:
            return self.viscosity and dim > 1
        return bool(self.balsara) and self.viscosity

    def as_dict(self) -> dict:
        """The configuration as a plain dict of its fields (names, not registry entries)."""
        return asdict(self)

"""Type stubs of orbitscope's native module (the Rust engine, by PyO3)."""

from os import PathLike
from typing import Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

class OrbitscopeError(ValueError):
    """A bad scenario, name or value, or a method that found no answer; the message is the
    command line's one line."""

def scenarios() -> list[str]:
    """The names of the built-in scenarios, in menu order."""

def load(name: Optional[str] = None, *, toml: Optional[str] = None) -> Scenario:
    """A built-in scenario by name, a TOML file by path, or TOML text (``toml=``)."""

class Scenario:
    """A loaded scenario: one system configured by one file."""

    @property
    def kind(self) -> str:
        """Its kind (menu entry): "compass", "devil-stick", "rimless-wheel", …"""
    @property
    def system(self) -> str:
        """The registered system that serves it."""
    @property
    def source(self) -> str:
        """The built-in's name, the path, or "<toml>"."""
    @property
    def description(self) -> str:
        """The file's free text."""
    @property
    def params(self) -> dict[str, float]:
        """Its named numbers as the file names them ("walker.slope_rad": 0.05, …)."""
    def with_params(self, values: Mapping[str, float]) -> Scenario:
        """This scenario with some named numbers set; an unknown name or a refused value raises."""
    def cycle(self) -> Cycle:
        """Its periodic cycle, found by the system's own method."""
    def lqr(
        self, q: Optional[Sequence[float]] = None, r: Optional[Sequence[float]] = None
    ) -> Lqr:
        """The hybrid transverse LQR on the cycle: diag Q (also at the jump) and diag R, the
        scenario's own where not given."""
    def simulate(
        self,
        steps: int,
        perturb: Optional[Mapping[str, float]] = None,
        tol: Optional[float] = None,
        dt: Optional[float] = None,
        motion: Optional[bool] = None,
    ) -> Walk:
        """Walks the return map from the cycle's point plus offsets by coordinate name, each
        return integrated to `tol` (the system's own without); the motion between the points
        is sampled at the integrator's steps, or every `dt` s, and kept up to 2 million samples
        (motion=True: an error beyond; motion=False: never kept)."""
    def sweep(self, name: str, values: Union[Sequence[float], npt.NDArray[np.float64]]) -> Sweep:
        """Follows the cycle over the named number `name` taking `values`."""
    def basin(
        self,
        grid: int = 64,
        max_steps: int = 50,
        axes: Optional[tuple[str, str]] = None,
        half_range: Optional[tuple[float, float]] = None,
    ) -> Basin:
        """Classifies the starts of a slice of the section through the cycle's point."""

class Cycle:
    """A periodic cycle as its system's method found it."""

    @property
    def period_s(self) -> float: ...
    @property
    def names(self) -> list[str]:
        """The names of `x0`'s coordinates."""
    @property
    def x0(self) -> npt.NDArray[np.float64]:
        """The state where the cycle crosses its section (just after the reset)."""
    @property
    def multipliers(self) -> npt.NDArray[np.complex128]:
        """The return map's multipliers by decreasing modulus."""
    @property
    def spectral_radius(self) -> float: ...
    @property
    def map(self) -> str:
        """Which return map the multipliers are of."""
    @property
    def route(self) -> str:
        """How the system's method computed them: "variational", "transverse" or "differences"."""
    def multipliers_by(self, route: str) -> npt.NDArray[np.complex128]:
        """The multipliers by `route`: the cycle's own, or "differences" (eigenvalues of
        `jacobian()`)."""
    def jacobian(self, h_rel: float = 1e-5, tol: float = 1e-12) -> npt.NDArray[np.float64]:
        """The return map's Jacobian at z* on the section's coordinates, by central differences."""
    def transverse(self) -> Transverse:
        """The cycle's hybrid transverse linearization."""
    @property
    def physical(self) -> Optional[bool]:
        """Whether the contact can carry the cycle out (None: not checked)."""
    @property
    def unphysical(self) -> Optional[list[str]]:
        """Why it is not physical (empty when it is; None: not checked)."""
    @property
    def seconds(self) -> float:
        """Wall time of the system's method, s, measured in the engine (NaN in a sweep)."""
    def to_json(self) -> str:
        """The cycle as the command line's JSON."""

class Walk:
    """A walk of the return map: the points on the section, start first."""

    @property
    def coords(self) -> list[str]: ...
    @property
    def fixed_point(self) -> npt.NDArray[np.float64]: ...
    @property
    def z(self) -> npt.NDArray[np.float64]:
        """One row per return (row 0: the start), one column per coordinate."""
    @property
    def distances(self) -> npt.NDArray[np.float64]:
        """|z − z*| of each row."""
    @property
    def failed_at(self) -> Optional[int]:
        """The return (1-based) whose start failed, or None."""
    @property
    def t(self) -> npt.NDArray[np.float64]:
        """The motion's sample times from the walk's start, s (each event twice)."""
    @property
    def x(self) -> npt.NDArray[np.float64]:
        """The system's state at those times, one row each (columns: `state_names`)."""
    @property
    def state_names(self) -> list[str]: ...
    @property
    def events(self) -> npt.NDArray[np.float64]:
        """The events' times from the walk's start, s."""
    @property
    def event_names(self) -> list[str]: ...
    def to_csv(self, path: Union[str, PathLike[str]], motion: bool = False) -> None:
        """Writes the walk as CSV (a row per return, or per sample of the motion), whole or
        not at all."""
    def __len__(self) -> int: ...

class Sweep:
    """The cycle at each value of a named number and where its stability changes."""

    @property
    def param(self) -> str: ...
    @property
    def values(self) -> npt.NDArray[np.float64]: ...
    @property
    def period_s(self) -> npt.NDArray[np.float64]:
        """NaN where no cycle was found."""
    @property
    def spectral_radius(self) -> npt.NDArray[np.float64]:
        """NaN where no cycle was found."""
    @property
    def leading(self) -> npt.NDArray[np.complex128]:
        """The leading multiplier at each value (NaN where none)."""
    @property
    def cycles(self) -> list[Optional[Cycle]]: ...
    @property
    def errors(self) -> list[Optional[str]]: ...
    @property
    def crossings(self) -> list[dict[str, object]]:
        """kind, at, bracket, between, stable_before, leading, bisections."""
    @property
    def seconds(self) -> float: ...
    def to_json(self) -> str:
        """The sweep as `orbitscope sweep --param … --json`."""
    def __len__(self) -> int: ...

class Transverse:
    """A cycle's hybrid transverse linearization: d/dτ x⊥ = A x⊥ + B u, x⊥(0+) = L x⊥(T−)."""

    @property
    def coords(self) -> list[str]:
        """x⊥'s coordinates with their units."""
    @property
    def inputs(self) -> list[str]:
        """u's inputs with their units (none for a passive walker)."""
    @property
    def tau(self) -> npt.NDArray[np.float64]:
        """The samples' times on [0, T], s."""
    @property
    def A(self) -> npt.NDArray[np.float64]:
        """A(τ), (k, n, n)."""
    @property
    def B(self) -> npt.NDArray[np.float64]:
        """B(τ), (k, n, m)."""
    @property
    def L(self) -> npt.NDArray[np.float64]:
        """The jump, (n, n)."""
    @property
    def A0(self) -> npt.NDArray[np.float64]:
        """The open loop's monodromy L Φ⊥(T)."""
    @property
    def multipliers(self) -> npt.NDArray[np.complex128]:
        """A0's eigenvalues by decreasing modulus."""
    def to_json(self) -> str:
        """As JSON."""

class Lqr:
    """The hybrid transverse LQR on a cycle: u = −K(τ) x⊥, K = R⁻¹ Bᵀ P."""

    @property
    def coords(self) -> list[str]: ...
    @property
    def inputs(self) -> list[str]: ...
    @property
    def Q(self) -> npt.NDArray[np.float64]:
        """diag Q used (also at the jump)."""
    @property
    def R(self) -> npt.NDArray[np.float64]:
        """diag R used."""
    @property
    def tau(self) -> npt.NDArray[np.float64]: ...
    @property
    def K(self) -> npt.NDArray[np.float64]:
        """The gains, (k, m, n)."""
    @property
    def P(self) -> npt.NDArray[np.float64]:
        """The periodic Riccati solution, (k, n, n)."""
    @property
    def closed_loop_multipliers(self) -> npt.NDArray[np.complex128]: ...
    @property
    def open_loop_multipliers(self) -> npt.NDArray[np.complex128]: ...
    @property
    def rho(self) -> float:
        """The closed loop's spectral radius."""
    @property
    def convergence(self) -> tuple[int, float]:
        """Periods the Riccati iteration took, and its periodicity residual."""
    def to_json(self) -> str:
        """As JSON."""

class Basin:
    """A classified slice of the section through the cycle's point."""

    @property
    def fates(self) -> npt.NDArray[np.int64]:
        """fates[row, col]: the index of the fate in `names`."""
    @property
    def steps(self) -> npt.NDArray[np.int64]:
        """Returns to converge, the other orbit's period, the return it fell in; 0 undecided."""
    @property
    def names(self) -> list[str]:
        """converged, periodic, fell, rest, undecided."""
    @property
    def axes(self) -> tuple[str, str]:
        """The coordinates of the columns and of the rows."""
    @property
    def coords(self) -> list[str]: ...
    @property
    def fixed_point(self) -> npt.NDArray[np.float64]: ...
    @property
    def x_offsets(self) -> npt.NDArray[np.float64]: ...
    @property
    def y_offsets(self) -> npt.NDArray[np.float64]: ...
    @property
    def counts(self) -> dict[str, int]:
        """converged, other_attractor, fell, undecided."""
    @property
    def seconds(self) -> float: ...

def render(
    scenario: Scenario,
    time_s: float = 1.0,
    size: tuple[int, int] = (1280, 720),
    view: Optional[str] = None,
    picture: Optional[str] = None,
    perturb: Optional[str] = None,
) -> npt.NDArray[np.uint8]:
    """The app's frame of `scenario` at `time_s`, rendered offscreen: (H, W, 4) uint8."""

"""springnet: thermal fracture of 2D spring networks, from Python.

The module runs the same solver, writes the same LAMMPS decks and makes the same statistical
comparisons as the `springnet` command line (docs/guide/python.md; each command's page in
docs/guide/). A function that is given an output folder writes there exactly what the command
writes, so folders made from Python and from the command line can be mixed freely.

Units are reduced Lennard-Jones units throughout: lengths in l0 (the rest length of a spring),
times in tau, mass 1, kB = 1, energies in mu l0^2 with mu the spring constant. Stresses are in
units of mu: sigma = -P_yy / mu, kinetic part included, positive under tension. Strain is
(Ly - Ly0) / Ly0. T* = kT / (mu l0^2) is dimensionless, so kT = T* mu (0.1 at T* = 1e-4 and
mu = 1000).

Errors: bad input raises the builtin ValueError with the command line's message; I/O problems
raise OSError; an unstable integration raises NumericalError; Ctrl-C raises KeyboardInterrupt.
Comparisons never raise because the sets differ: they return a Comparison whose `agree` is False.
The command line's warnings (a T* at the melting scale, a resumed run, ...) are UserWarnings.
"""

import os
from collections.abc import Mapping, Sequence
from typing import Any, Literal, TypedDict

import numpy
import numpy.typing
from typing_extensions import TypeAlias, Unpack

__version__: str
"""The version of springnet, the same as `springnet --version` prints."""

_Path: TypeAlias = str | os.PathLike[str]
_FloatArray: TypeAlias = numpy.typing.NDArray[numpy.float64]
_IntArray: TypeAlias = numpy.typing.NDArray[numpy.int64]
_Box: TypeAlias = tuple[tuple[float, float], tuple[float, float]]
_Table: TypeAlias = dict[str, numpy.typing.NDArray[Any] | list[str]]
_StretchByType: TypeAlias = Mapping[int, float] | Mapping[str, float] | Mapping[int | str, float]

_SceneKeys = TypedDict(
    "_SceneKeys",
    {
        "size": int | None,
        "p": float | None,
        "tstar": float | None,
        "lambda": float | None,
        "lambda_": float | None,
        "unbreakable": bool | None,
        "erate": float | None,
        "max_strain": float | None,
        "equilibrate": float | None,
        "dt": float | None,
        "damp": float | None,
        "mu": float | None,
        "bond_coeff": float | None,
        "break_interval": float | None,
        "thermo_interval": float | None,
        "break_every": int | None,
        "thermo": int | None,
        "scheme": Literal["paper", "fast"] | None,
        "seed": int | None,
        "noise_seed": int | None,
        "noise": Literal["fast", "lammps"] | None,
        "until_failure": bool | None,
        "break_during_equilibration": bool | None,
        "threads": int | None,
        "integrator": Literal["lammps", "gjf", "baoab", "bd"] | None,
        "break_stretch_by_type": _StretchByType | None,
        "rest_length": Literal["coeffs", "initial"] | None,
        "protocol": Literal["dynamics", "aqs"] | None,
        "aqs_strain_step": float | None,
        "fire_force_tolerance": float | None,
    },
    total=False,
)

# Errors ------------------------------------------------------------------------------------------

class SpringnetError(Exception):
    """Base of the module's errors that are not bad input.

    Bad input (a scene value, a data file, a folder that holds something else) raises the builtin
    ValueError instead, and I/O problems raise OSError, so `except SpringnetError` catches what
    went wrong in a computation: NumericalError, and the failures of external runs such as a
    LAMMPS run that stopped with an ERROR line.
    """

class NumericalError(SpringnetError):
    """The integration became unstable (the command line's exit 3).

    When the run had an output folder, its status.json says failed with the reason, and
    trace.csv and broken.csv keep the rows written so far; the message says where.
    """

# Scene -------------------------------------------------------------------------------------------

class Scene:
    """Every parameter of one simulation, as a scene file or the scene flags give it.

    `Scene()` is the embedded default scene, the paper's figure 1(b): L = 128, p = 0.65,
    T* = 1e-4, lambda = 0.03 l0, erate = 0.001 / tau, max_strain = 1.0, equilibrate = 50 tau,
    dt = 0.001 tau, damp = 0.1 tau, mu = 1000, run until failure. Keyword arguments are laid over
    it the way command-line flags are laid over a scene file (docs/guide/scene.md, "Layers").

    Keys (the keys of a scene file; `lambda_` is the same key as `lambda`, which is a Python
    keyword, so `Scene(lambda_=0.05)` and `Scene(**{"lambda": 0.05})` are the same scene):

    - size (int, nodes): nodes per side L of the L x L periodic triangular lattice; even, >= 4.
    - p (float): probability that each lattice bond is kept, in [0, 1].
    - tstar (float): reduced temperature T* = kT / (mu l0^2), >= 0.
    - lambda / lambda_ (float, l0): rupture stretch, a bond breaks beyond l0 + lambda; giving it
      makes the scene breakable.
    - unbreakable (bool): no rupture at all; not together with lambda in one call (ValueError).
    - erate (float, 1/tau): engineering strain rate along y.
    - max_strain (float): final strain (Ly - Ly0) / Ly0.
    - equilibrate (float, tau): equilibration at the rest box before pulling.
    - dt (float, tau): timestep; must divide the intervals.
    - damp (float, tau): Langevin damping time m / gamma (friction gamma = 10 at damp = 0.1).
    - mu (float, energy / l0^2): spring constant, also the unit of stress and of T*.
    - bond_coeff (float, energy / l0^2): LAMMPS's harmonic K of the scene's spring,
      E = K (r - r0)^2, so the force constant is 2 K; default mu / 2. A data file's own Bond
      Coeffs win.
    - break_interval (float, tau): time between rupture checks.
    - thermo_interval (float, tau): time between trace rows.
    - break_every (int, steps): rupture checks every N steps, whatever dt is.
    - thermo (int, steps): trace rows every N steps, whatever dt is.
    - scheme (str): "paper" (the lammps integrator at dt = 0.001 tau) or "fast" (GJF at
      dt = 0.02 tau, 0.01 tau below damp = 0.02 tau: the validated fast path).
    - seed (int): network seed (which bonds are kept).
    - noise_seed (int): thermal-noise seed, 1 ... 900000000; derived from seed when not set.
    - noise (str): "fast" (counter-based, independent of the thread count) or "lammps"
      (LAMMPS's RanMars in fix langevin's order, one thread).
    - until_failure (bool): stop once the network no longer percolates in y; False runs on to
      max_strain (the command line's --full-strain).
    - break_during_equilibration (bool): rupture checks during the equilibration too (False:
      bonds break only once the deformation starts); bonds broken then are in Run.broken at
      steps up to 0 (step 0 is the deformation's start) and strain 0. The equilibration must
      be a whole number of rupture and trace intervals.
    - threads (int): worker threads of one native run; the trace does not depend on it.
    - integrator (str): "lammps" (fix nve + fix langevin), "gjf", "baoab" or "bd"
      (overdamped); only "lammps" and "gjf" have LAMMPS decks.
    - break_stretch_by_type (dict {bond type: lambda in l0}): a rupture stretch per bond type of
      a data file; the other types break beyond r0 + lambda.
    - rest_length (str): "coeffs" (each bond's rest length is its type's r0) or "initial" (its
      length in the data file).
    - protocol (str): "dynamics" (Langevin dynamics at erate, the paper's; the default) or
      "aqs" (athermal quasi-static: strain steps, each followed by a FIRE minimisation and the
      rupture rule, the furthest bond beyond its rupture length breaking first; T* = 0 only).
    - aqs_strain_step (float): strain added per AQS step (default 1e-3).
    - fire_force_tolerance (float): FIRE stops when no node feels a force above this
      (energy / l0; default 1e-4).

    A key given as None is left unset. Keys that set the same thing are refused together in one
    call, as on one command line: scheme with integrator or dt, break_every with break_interval,
    thermo with thermo_interval. A scene is checked when it is made (by `Scene()`, `from_toml`
    and `replace`): an unknown key or a refused value raises ValueError with the command line's
    message. Scenes are immutable; `replace` makes a new one.
    """

    def __init__(self, **keys: Unpack[_SceneKeys]) -> None:
        """The embedded default scene (figure 1(b)) with `keys` laid over it.

        Units as in the class docstring: lengths in l0, times in tau, rates in 1/tau, mu in
        energy / l0^2, tstar dimensionless.
        """

    @staticmethod
    def from_toml(path: _Path) -> Scene:
        """Read a scene file (TOML) as `springnet --scene FILE` reads it.

        The file takes the place of the embedded scene; keys it leaves out take the built-in
        defaults (docs/guide/scene.md), which equal the embedded scene's in every key except
        until_failure (False unless the file says true). Values in the file's units: lengths
        in l0, times in tau. A file that cannot be used raises ValueError naming the file and
        the line.
        """

    def to_toml(self) -> str:
        """This scene as the text of a scene file, with every key it sets.

        `Scene.from_toml` of the text, written to a file, gives a scene equal to this one, and
        so does `springnet --scene FILE`. Units as in a scene file: lengths in l0, times in tau.
        """

    def replace(self, **keys: Unpack[_SceneKeys]) -> Scene:
        """A new scene: `keys` laid over this one, as flags over a scene file.

        This scene is not changed. A scheme replaces an integrator and dt set below it; an
        integrator or dt refines a scheme set below it. Units as in `Scene`.
        """

    def as_dict(self) -> dict[str, object]:
        """The keys this scene sets, under their scene-file names ("lambda", not "lambda_").

        Keys left to the built-in defaults are absent; `validate()` gives every value. Lengths
        in l0, times in tau, erate in 1/tau, mu in energy / l0^2.
        """

    def validate(self) -> dict[str, object]:
        """Check the scene and return the run configuration it gives, every default filled in.

        This is what a run of the scene would use: the times in tau with the step counts derived
        from dt (equilibration, deformation, rupture checks, trace rows), the scheme, the seeds,
        in the form a run's summary.json records under "scene" (docs/guide/run.md). Raises
        ValueError with the command line's message when a value is refused (L odd or below 4,
        p outside [0, 1], a dt that does not divide an interval, ...).
        """

    def __eq__(self, other: object) -> bool:
        """True when the two scenes set the same keys to the same values."""

    def __repr__(self) -> str:
        """`springnet.Scene(key=value, ...)` with the keys this scene sets."""

# Network -----------------------------------------------------------------------------------------

class Network:
    """A network of nodes and harmonic springs in a periodic 2D box, as a LAMMPS data file holds it.

    Give it to `run`, `deck` or `lammps` in place of the scene's generated lattice, as the
    command line's `--network FILE`: each bond type runs its own spring, every node has the one
    mass, and the scene's mu stays the unit of stress (sigma = -P_yy / mu) and sets kT = T* mu.
    """

    def __init__(
        self,
        positions: numpy.typing.ArrayLike,
        bonds: numpy.typing.ArrayLike,
        box: tuple[float, float] | tuple[tuple[float, float], tuple[float, float]],
        bond_types: numpy.typing.ArrayLike | None = None,
        bond_coeffs: Mapping[int, tuple[float, float]] | None = None,
        mass: float = 1.0,
        velocities: numpy.typing.ArrayLike | None = None,
    ) -> None:
        """A network from arrays.

        - positions: (N, 2) floats, node positions in l0.
        - bonds: (M, 2) ints, the two nodes of each bond as 0-based indices into positions.
        - box: (lx, ly) in l0, the box [0, lx] x [0, ly], or ((xlo, xhi), (ylo, yhi)) in l0.
        - bond_types: (M,) ints, the LAMMPS bond type of each bond, from 1; default all 1.
        - bond_coeffs: {bond type: (K, r0)} in LAMMPS's bond_style harmonic convention
          E = K (r - r0)^2 (K in energy / l0^2, so the spring constant is 2 K; r0 in l0), one
          entry for every type from 1 to the largest. Default: the scene's spring, K = mu / 2
          and r0 = 1, for every type.
        - mass: the mass of every node (mass units; 1 is the model's).
        - velocities: (N, 2) floats, initial velocities in l0 / tau; default at rest.

        The network is checked as a data file is (docs/model.md, "Data files given with
        --network"): no bond joins a node to itself or names a node that does not exist, every
        bond is shorter than half the box, nodes up to one box length outside are wrapped in.
        What is refused raises ValueError with the data-file reader's message.
        """

    @staticmethod
    def from_data(path: _Path) -> Network:
        """Read a LAMMPS data file (atom_style bond, 2D), as `--network FILE` reads it.

        Positions in l0, the box in l0, each type's Bond Coeffs (K, r0) as E = K (r - r0)^2.
        A file the reader refuses raises ValueError naming the file and line.
        """

    def to_data(self, path: _Path) -> None:
        """Write the network as a LAMMPS data file (atom_style bond) that LAMMPS and OVITO read.

        A network made from arrays is written with atom and bond ids equal to the 0-based
        indices plus 1, positions and the box in l0, Masses, Velocities (l0 / tau) when it has
        any, and, when bond_coeffs were given, Bond Coeffs as harmonic K r0
        (E = K (r - r0)^2, K in energy / l0^2, r0 in l0). A network read with `from_data` is
        written as its file was.
        Raises OSError when the file cannot be written.
        """

    @property
    def positions(self) -> _FloatArray:
        """(N, 2) float64: node positions in l0."""

    @property
    def bonds(self) -> _IntArray:
        """(M, 2) int64: the two nodes of each bond, 0-based indices into `positions`."""

    @property
    def bond_types(self) -> _IntArray:
        """(M,) int64: the LAMMPS bond type of each bond, from 1."""

    @property
    def box(self) -> _Box:
        """((xlo, xhi), (ylo, yhi)): the periodic box, in l0."""

    @property
    def mass(self) -> float:
        """The mass of every node (mass units; 1 in the model)."""

    @property
    def n_nodes(self) -> int:
        """N, the number of nodes."""

    @property
    def n_bonds(self) -> int:
        """M, the number of bonds."""

# Results -----------------------------------------------------------------------------------------

class Run:
    """The result of one run, native or LAMMPS: a run folder's files as arrays.

    Returned by `run`, `lammps` and `load`, and listed in `Sweep.runs`.
    """

    trace: dict[str, _FloatArray]
    """The stress-strain trace, trace.csv's columns as float64 1-D arrays of equal length.

    One row every trace interval of the deformation, from its start (step 0):
    - "step": step of the deformation (the equilibration is not counted), steps.
    - "time": time since the deformation began, tau.
    - "strain": (Ly - Ly0) / Ly0, dimensionless.
    - "stress": -P_yy / mu, kinetic part included, positive under tension; stress / mu.
    - "temperature": kinetic temperature kT in energy units (mu l0^2), T* x mu, not T*
      (0.1 at T* = 1e-4 with mu = 1000).
    - "broken": bonds broken so far, count.
    - "stress_virial": the virial part of "stress" alone, stress / mu.
    - "ly": box length along y, l0.
    - "bonds": intact bonds, count.
    """

    broken: dict[str, numpy.typing.NDArray[Any]]
    """Every broken bond, broken.csv's columns as 1-D arrays, one entry per bond in check order.

    - "step" (int64, steps): the rupture check at which it broke (deformation numbering).
    - "strain" (float64, dimensionless): the strain of the box that check saw.
    - "bond" (int64): the bond id, from 1, as in the deck's network.data.
    - "i", "j" (int64): the atom ids of its two nodes, from 1 as in LAMMPS (atom id i is the
      node at 0-based index i - 1 of a generated lattice).
    """

    summary: dict[str, Any]
    """summary.json: peak_stress (stress / mu), peak_strain, failure_strain (None if it never
    failed), broken_fraction_at_peak, mean_temperature (kT, energy), the validated scene under
    "scene", the scheme under "scheme", wall_seconds (s), ... (docs/guide/run.md).

    summary.json is written when a run finishes, so `load` of a folder whose run has not
    finished gives None here.
    """

    positions: _FloatArray | None
    """(N, 2) float64: node positions at the end of the run in l0, wrapped into the final box.

    Read from the folder's final.data, which `run` writes (and `springnet run --write-final`);
    None for a LAMMPS run and for a folder without final.data.
    """

    bonds: _IntArray | None
    """(M, 2) int64: the bonds still intact at the end, as 0-based indices into `positions`;
    None when `positions` is None."""

    box: _Box | None
    """((xlo, xhi), (ylo, yhi)): the final box in l0; None when `positions` is None."""

    out: str | None
    """The run folder, or None when the run was asked for without one."""

    status: str
    """The run's status as status.json says it: "finished", "running", "failed" or
    "interrupted"; "none" for a folder without status.json."""

class Comparison:
    """The result of `compare` or `crosscheck`: the verdict, the table and the report."""

    agree: bool
    """True when no quantity differs at family-wise error alpha (the command line's exit 0)."""

    verdict: str
    """The verdict text the command line prints (`VERDICT: AGREE ...` or `VERDICT: DIFFER ...`)."""

    differing: list[str]
    """The quantities that differ, a binned one with its strain bin; empty when the sets agree."""

    table: _Table
    """comparison.csv's columns: numbers as numpy arrays (int64 for a column of whole numbers
    such as a_n, float64 otherwise, NaN for an empty cell), text columns (quantity, family,
    test, verdict) as lists of str. Values in each quantity's unit: stress / mu for stresses, strain
    for strains, fraction of the bonds for broken fractions, kT (energy) for mean_temperature
    (docs/guide/compare.md)."""

    report: str
    """Path of report.md (the verdict, the table, the resolution and the charts)."""

    out: str
    """The folder with report.md, comparison.csv and the charts."""

    def __bool__(self) -> bool:
        """`agree`: `if springnet.compare(a, b): ...`."""
        ...

class Sweep:
    """A sweep folder read back: its tables and its finished runs."""

    table: _Table
    """summary.csv, one row per grid point: size, p, tstar, lambda (l0), n, and the mean and SEM
    of each descriptor (peak_stress and peak_stress_sem in stress / mu, peak_strain, ...).
    Numbers as numpy arrays (int64 for a column of whole numbers such as size and n, float64
    otherwise, NaN for a missing value), text columns as lists of str; empty when the folder
    has no summary.csv yet."""

    results: _Table
    """results.csv, one row per finished run: name, engine, size, p, tstar, lambda (l0), seed,
    and its descriptors (peak_stress in stress / mu, failure_strain, wall_seconds in s, ...)."""

    runs: list[Run]
    """The finished run folders under runs/, each read as `load` reads it."""

    out: str
    """The sweep folder."""

# Functions ---------------------------------------------------------------------------------------

def run(
    scene: Scene,
    network: _Path | Network | None = None,
    out: _Path | None = None,
    threads: int | None = None,
    progress: bool = False,
    overwrite: bool = False,
    force: bool = False,
    checkpoint_every: float | None = None,
) -> Run:
    """Run the native solver on one scene, as `springnet run` does (docs/guide/run.md).

    - scene: the scene; times in tau, lengths in l0.
    - network: a LAMMPS data file (path) or a Network in place of the generated lattice.
    - out: the run folder: trace.csv, broken.csv, summary.json and status.json as
      `springnet run` writes them, and final.data (the network at the end, a LAMMPS data file).
      None runs in a temporary folder and keeps nothing on disk; the results are in the Run.
      Given again over an interrupted run of the same scene, the run resumes from its
      checkpoint; over a finished run or a run of another scene it is refused (ValueError)
      unless overwrite is True.
    - threads: worker threads, in place of the scene's threads; the trace does not depend on it.
    - progress: show a progress bar on standard error (when it is a terminal).
    - overwrite: replace what `out` holds with a run from the start.
    - force: run even with a dt above the integrator's stability limit (0.0258 tau for the
      lammps integrator at mu = 1000).
    - checkpoint_every: tau of simulated time between checkpoints in `out`; None: 50 tau for
      runs longer than 200 tau, else only when interrupted.

    The GIL is released while the run computes, so other Python threads keep running. The trace
    is bit-identical to that of `springnet run` with the same scene on the same machine.

    Raises ValueError for bad input, OSError for I/O problems, NumericalError when the
    integration becomes unstable, and KeyboardInterrupt on Ctrl-C (which Python delivers to the
    main thread only); then the run folder, when `out` was given, holds a checkpoint and says
    interrupted, and calling `run` again with the same scene and `out` (or
    `springnet run --resume DIR`) continues it.
    """

def load(run_dir: _Path) -> Run:
    """Read a run folder, from `run` or `lammps` or from `springnet run`, `lammps` or `import`.

    Units as in `Run`. positions, bonds and box come from the folder's final.data and are None
    without one (a LAMMPS run, or a command-line run without --write-final). Raises ValueError
    for a folder that is not a run folder (no trace.csv) and OSError when its files cannot be
    read.
    """

def deck(
    scene: Scene,
    out: _Path,
    network: _Path | Network | None = None,
    protocol: Literal["fracture", "unbreakable", "modulus"] | None = None,
    force: bool = False,
    equilibrate: float | None = None,
) -> str:
    """Write the LAMMPS deck of a scene (network.data, in.springnet and, but for the modulus
    protocol, scene.json) into `out`.

    As `springnet deck` (docs/guide/deck.md): `lmp -in in.springnet` runs it unchanged, with
    bond_coeff K = mu / 2 (energy / l0^2), kT = T* mu and timesteps in tau. protocol: "fracture"
    (extension with rupture), "unbreakable" (extension without rupture) or "modulus" (the linear
    protocol on the pruned network); None: as the scene says. force writes a deck even for a dt
    above the stability limit. The integrator must be "lammps" or "gjf" (ValueError otherwise).
    Returns the folder.
    """

def lammps(
    scene: Scene,
    out: _Path,
    lmp: _Path | None = None,
    np: int = 1,
    network: _Path | Network | None = None,
    overwrite: bool = False,
    force: bool = False,
) -> Run:
    """Write the deck into `out`, run LAMMPS on it and read its output, as `springnet lammps`.

    - lmp: the LAMMPS executable; None: `lmp` on the PATH.
    - np: MPI ranks; 1 runs lmp serially, more run it under mpirun.
    - overwrite: replace a finished run in `out` (otherwise refused, ValueError).
    - force: run even with a dt above the stability limit.

    The Run has the same trace, broken and summary as a native run (stress / mu, strain, time
    in tau, temperature as kT) and no positions. A failed LAMMPS run raises SpringnetError with
    LAMMPS's ERROR line and the log's path; Ctrl-C stops LAMMPS with its ranks and raises
    KeyboardInterrupt (a LAMMPS run cannot be resumed: running it again starts anew).
    """

def compare(
    set_a: _Path,
    set_b: _Path,
    out: _Path | None = None,
    alpha: float = 0.05,
    margin: float = 0.05,
    bin: float = 0.01,
) -> Comparison:
    """Compare two sets of run folders statistically, as `springnet compare` does.

    The statistics are those of docs/guide/compare.md.

    - set_a, set_b: folders whose subfolders are run folders; A is the reference, differences
      are B - A. Runs are paired by network seed when both sets hold the same seeds.
    - out: folder for report.md, comparison.csv and the charts; None: compare-A-vs-B beside
      set_a.
    - alpha: family-wise error rate over all tests (Holm), in (0, 1).
    - margin: equivalence margin as a fraction of each quantity's scale (the mean peak stress
      for the stress bins).
    - bin: width of the strain bins (strain).

    A difference is a result, not an error: the Comparison says agree = False. Bad input
    (fewer than two finished runs in a set, no common strain range) raises ValueError.
    """

def crosscheck(
    scene: Scene,
    seeds: int,
    out: _Path,
    lmp: _Path | None = None,
    np: int = 1,
    jobs: int | None = None,
    alpha: float = 0.05,
    margin: float = 0.05,
    bin: float = 0.01,
    lammps_integrator: Literal["lammps", "gjf"] | None = None,
    lammps_dt: float | None = None,
) -> Comparison:
    """Run the same networks natively and in LAMMPS and compare them, as `springnet crosscheck`.

    - seeds: networks (seeds scene.seed, scene.seed + 1, ...), each run once per engine; >= 2.
    - out: the folder for lammps/seed_NNNN, native/seed_NNNN, the report and crosscheck.json.
    - lmp, np: the LAMMPS executable (None: `lmp` on the PATH) and its MPI ranks per run.
    - jobs: runs at once; None: the number of cores.
    - alpha, margin, bin: as in `compare` (margin a fraction of each quantity's scale, bin in
      strain).
    - lammps_integrator, lammps_dt (tau): the LAMMPS side's scheme; None: the native side's.

    LAMMPS is set A, native set B. Finished runs in `out` are kept, so after an interruption
    (KeyboardInterrupt) calling it again does only the missing runs (docs/guide/crosscheck.md).
    When runs fail, SpringnetError names them; the others are kept.
    """

def sweep(
    scene: Scene,
    out: _Path,
    sizes: Sequence[int] | None = None,
    p: Sequence[float] | None = None,
    tstar: Sequence[float] | None = None,
    lambda_: Sequence[float] | None = None,
    seeds: int = 1,
    engine: Literal["native", "lammps"] = "native",
    jobs: int | None = None,
    lmp: _Path | None = None,
    np: int = 1,
) -> _Table:
    """Run a grid of scenes x seeds in parallel, as `springnet sweep` (docs/guide/sweep.md).

    - scene: the base scene of every run; sizes (nodes per side), p, tstar (T*) and lambda_
      (l0) are the grid, each None for the scene's own value.
    - seeds: networks per grid point (seeds scene.seed, scene.seed + 1, ...).
    - engine: "native" or "lammps"; lmp and np as in `lammps`.
    - jobs: runs at once; None: the number of cores.
    - out: the sweep folder (plan.json, runs/, results.csv, summary.csv). Calling it again
      does only the runs that have not finished.

    Returns summary.csv, one row per grid point: numbers as numpy arrays (int64 for a column
    of whole numbers such as size and n, float64 otherwise, NaN where a value is missing), text
    columns as lists of str; the mean of each descriptor under its own name and its SEM under
    NAME_sem (peak_stress in stress / mu, peak_strain in strain, ...). `load_sweep(out)` gives
    results.csv and the runs. When runs fail, NumericalError is raised after the others have
    finished and the tables are written; calling `sweep` again retries the failed ones. Ctrl-C
    stops the runs under way and raises KeyboardInterrupt; calling it again does the rest.
    """

def load_sweep(dir: _Path) -> Sweep:
    """Read a sweep folder: summary.csv, results.csv and the finished runs.

    Units as in `sweep` and `Run`. Raises ValueError for a folder that is not a sweep folder
    and OSError when its files cannot be read.
    """

def modulus(
    scene: Scene,
    seeds: int = 1,
    out: _Path | None = None,
    engine: Literal["native", "lammps"] = "native",
    jobs: int | None = None,
    equilibrate: float | None = None,
    average: float = 1900.0,
    strain: float = 0.015,
    sample_interval: float = 0.1,
    network: _Path | Network | None = None,
    lmp: _Path | None = None,
    np: int = 1,
    reuse: bool = False,
    force: bool = False,
) -> dict[str, Any]:
    """The linear modulus protocol, as `springnet modulus` (docs/guide/modulus.md).

    Each network is pruned to the cluster that percolates in y, equilibrated and averaged at
    strain 0 and at `strain`; nothing breaks (the scene is run unbreakable, and its erate,
    max_strain, rupture intervals and until_failure have no effect).

    - seeds: networks (seeds scene.seed, scene.seed + 1, ...).
    - out: folder for modulus.json, status.json and each network's result; None writes nothing.
    - engine: "native" or "lammps"; jobs: networks at once (None: the number of cores).
    - equilibrate: equilibration at each strain in tau; None: 100 tau.
    - average: averaging time at each strain, tau.
    - strain: the applied strain (dimensionless).
    - sample_interval: time between samples, tau.
    - network: a data-file path or a springnet.Network (then seeds must be 1); None: the
      scene's generated lattices.
    - lmp, np: the LAMMPS executable and its MPI ranks, for engine "lammps".
    - reuse: return the modulus.json in `out` without running when it holds this very point.
    - force: run even with a timestep far above the stability limit.

    Returns modulus.json: youngs_modulus and youngs_modulus_sem (units of mu), gamma_mech and
    its sem (l0^2 / strain^2), dr_fluc and its sem (l0), rest_displacement (l0), n_seeds,
    n_nodes_pruned, n_bonds_pruned, non_percolating_seeds, runs (one entry per network), the
    scene and the protocol (steps).
    """

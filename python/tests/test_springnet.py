"""The Python module against the command line and against Debian's LAMMPS.

Run by `make test` (after `make python` built the module into .venv/ and cargo built
target/release/springnet): `.venv/bin/python -m pytest python/tests`.
"""

import ast
import inspect
import json
import os
import shutil
import signal
import subprocess
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import springnet

ROOT = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SPRINGNET_BIN", ROOT / "target" / "release" / "springnet"))
SMALL = ROOT / "scenes" / "small.toml"
STUBS = ROOT / "python" / "springnet.pyi"

# Summary fields that measure the machine, not the run.
TIMING = {"wall_seconds", "ns_per_atom_step", "springnet_version", "vector_unit"}


def cli(*args):
    """The command line, its (exit code, stdout, stderr)."""
    done = subprocess.run([str(BIN), *map(str, args)], capture_output=True, text=True)
    return done.returncode, done.stdout, done.stderr


def cli_ok(*args):
    code, out, err = cli(*args)
    assert code == 0, f"springnet {' '.join(map(str, args))}: exit {code}\n{err}"
    return out


def trace_columns(path):
    """trace.csv parsed independently of the module: numpy's own CSV reader."""
    header = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, k] for k, name in enumerate(header)}


def without_timing(summary):
    return {k: v for k, v in summary.items() if k not in TIMING}


# A run of a few seconds (paper scheme, L = 32, 200 tau): long enough to interrupt.
LONG = dict(size=32, max_strain=0.2, erate=0.001, equilibrate=0.0, until_failure=False)


# --- bits equal to the command line -------------------------------------------------------


@pytest.mark.parametrize("noise", ["fast", "lammps"])
def test_run_is_bit_identical_to_the_command_line(tmp_path, noise):
    cli_ok("run", "--scene", SMALL, "--noise", noise, "--quiet", "--write-final",
           "--out", tmp_path / "cli")
    scene = springnet.Scene.from_toml(SMALL).replace(noise=noise)
    run = springnet.run(scene, out=tmp_path / "py")
    for name in ["trace.csv", "broken.csv", "final.data"]:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert without_timing(run.summary) == without_timing(cli_summary)

    # Without a folder: the same arrays, nothing kept.
    in_memory = springnet.run(scene)
    assert in_memory.out is None
    expected = trace_columns(tmp_path / "cli" / "trace.csv")
    assert list(in_memory.trace) == list(expected)
    for name, column in expected.items():
        assert in_memory.trace[name].dtype == np.float64
        np.testing.assert_array_equal(in_memory.trace[name], column, err_msg=name)
    assert in_memory.broken["bond"].dtype == np.int64
    assert len(in_memory.broken["bond"]) == int(expected["broken"][-1])


def test_final_network_is_the_run_end(tmp_path):
    run = springnet.run(springnet.Scene.from_toml(SMALL), out=tmp_path / "run")
    (xlo, xhi), (ylo, yhi) = run.box
    assert run.positions.shape == (run.summary["n_nodes"], 2)
    assert run.bonds.shape == (int(run.trace["bonds"][-1]), 2)
    assert np.all((run.positions[:, 0] >= xlo) & (run.positions[:, 0] < xhi))
    assert np.all((run.positions[:, 1] >= ylo) & (run.positions[:, 1] < yhi))
    # The box at the end is the last trace row's.
    assert yhi - ylo == pytest.approx(run.trace["ly"][-1], rel=1e-12)
    assert run.bonds.min() >= 0 and run.bonds.max() < run.summary["n_nodes"]


def test_load_reads_a_command_line_folder(tmp_path):
    cli_ok("run", "--scene", SMALL, "--quiet", "--out", tmp_path / "cli")
    run = springnet.load(tmp_path / "cli")
    assert run.status == "finished"
    assert run.positions is None  # no --write-final
    np.testing.assert_array_equal(run.trace["stress"],
                                  trace_columns(tmp_path / "cli" / "trace.csv")["stress"])
    with pytest.raises(ValueError, match="not a run folder"):
        springnet.load(tmp_path)


def test_network_from_arrays_runs_as_its_data_file(tmp_path):
    cli_ok("run", "--scene", SMALL, "--quiet", "--write-network", "--out", tmp_path / "lattice")
    data = tmp_path / "lattice" / "network.data"
    from_file = springnet.Network.from_data(data)
    arrays = springnet.Network(from_file.positions, from_file.bonds, from_file.box)
    assert arrays.n_nodes == from_file.n_nodes and arrays.n_bonds == from_file.n_bonds
    scene = springnet.Scene.from_toml(SMALL)
    run = springnet.run(scene, network=arrays, out=tmp_path / "arrays")
    cli_ok("run", "--scene", SMALL, "--quiet", "--network", data, "--out", tmp_path / "file")
    assert (tmp_path / "arrays" / "trace.csv").read_bytes() == \
        (tmp_path / "file" / "trace.csv").read_bytes()
    assert run.summary["network"]["path"] == "springnet.Network"

    # Its own springs and mass: twice the K doubles the stress of the unbroken start.
    stiff = springnet.Network(from_file.positions, from_file.bonds, from_file.box,
                              bond_coeffs={1: (1000.0, 1.0)}, mass=2.0)
    stiff_run = springnet.run(scene.replace(tstar=0.0, max_strain=0.005), network=stiff)
    plain_run = springnet.run(scene.replace(tstar=0.0, max_strain=0.005), network=from_file)
    assert stiff_run.summary["network"]["mass"] == 2.0
    assert stiff_run.trace["broken"][-1] == 0 and plain_run.trace["broken"][-1] == 0
    # No bond broke: an empty table, its whole-number columns still int64.
    assert len(plain_run.broken["step"]) == 0
    assert plain_run.broken["step"].dtype == np.int64 and plain_run.broken["bond"].dtype == np.int64
    ratio = stiff_run.trace["stress_virial"][-1] / plain_run.trace["stress_virial"][-1]
    assert 1.9 < ratio < 2.1, f"twice the K gave {ratio:.3f} times the stress"

    # Bond types with their own rest lengths, and velocities: the same run as the data file the
    # arrays are written as.
    kinds = np.where(np.arange(from_file.n_bonds) % 3 == 0, 2, 1)
    moving = springnet.Network(from_file.positions, from_file.bonds, from_file.box,
                               bond_types=kinds, bond_coeffs={1: (500.0, 1.0), 2: (500.0, 1.05)},
                               velocities=np.random.default_rng(5).normal(
                                   0.0, 0.01, (from_file.n_nodes, 2)))
    moving.to_data(tmp_path / "moving.data")
    short = scene.replace(max_strain=0.005)
    by_arrays = springnet.run(short, network=moving, out=tmp_path / "moving_arrays")
    cli_ok("run", "--scene", SMALL, "--max-strain", "0.005", "--quiet",
           "--network", tmp_path / "moving.data", "--out", tmp_path / "moving_file")
    assert (tmp_path / "moving_arrays" / "trace.csv").read_bytes() == \
        (tmp_path / "moving_file" / "trace.csv").read_bytes()
    # A third of the bonds 5 % short of their rest length push the box apart from the start.
    plain = springnet.run(short, network=from_file)
    assert by_arrays.trace["stress_virial"][0] < plain.trace["stress_virial"][0] - 1e-3


def test_network_arrays_are_checked():
    xy = np.array([[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(ValueError, match=r"bonds\[0\] = \(0, 5\)"):
        springnet.Network(xy, np.array([[0, 5]]), (4.0, 4.0))
    with pytest.raises(ValueError, match="positions: shape"):
        springnet.Network(np.zeros((2, 3)), np.array([[0, 1]]), (4.0, 4.0))
    with pytest.raises(ValueError, match="bond type 2"):
        springnet.Network(xy, np.array([[0, 1]]), (4.0, 4.0), bond_types=[2],
                          bond_coeffs={1: (500.0, 1.0)})
    with pytest.raises(ValueError, match="box"):
        springnet.Network(xy, np.array([[0, 1]]), 4.0)


# --- scenes -------------------------------------------------------------------------------

# Between them, every key of a scene file (two scenes: some keys exclude each other).
EVERY_KEY = [
    dict(size=8, p=0.7, tstar=1e-5, lambda_=0.04, unbreakable=False, erate=0.002,
         max_strain=0.5, equilibrate=1.0, dt=0.002, damp=0.2, mu=500.0, bond_coeff=400.0,
         break_interval=0.2,
         thermo_interval=0.2, seed=3, noise_seed=77, noise="lammps", until_failure=False,
         break_during_equilibration=True, threads=1, integrator="gjf", break_stretch_by_type={"1": 0.05},
         rest_length="initial"),
    dict(scheme="fast", break_every=10, thermo=20, unbreakable=True),
    dict(protocol="aqs", tstar=0.0, aqs_strain_step=0.002, fire_force_tolerance=1e-6),
]


def scene_file_keys():
    """The keys a scene file may hold, as the module's own error message lists them."""
    with pytest.raises(ValueError) as error:
        springnet.Scene(no_such_key=1)
    listed = str(error.value).split("expected one of", 1)[1]
    return {k.strip(" `\n") for k in listed.split(",")}


def test_every_scene_key_round_trips_through_toml(tmp_path):
    covered = set()
    for k, keys in enumerate(EVERY_KEY):
        scene = springnet.Scene(**keys)
        path = tmp_path / f"scene{k}.toml"
        path.write_text(scene.to_toml())
        again = springnet.Scene.from_toml(path)
        assert again == scene
        assert again.as_dict() == scene.as_dict()
        for key, value in keys.items():
            key = "lambda" if key == "lambda_" else key
            assert scene.as_dict()[key] == value, key
            covered.add(key)
    assert covered == scene_file_keys()
    assert springnet.Scene(**{"lambda": 0.05}) == springnet.Scene(lambda_=0.05)
    assert springnet.Scene(size=None) == springnet.Scene()


def test_a_scene_pickles_so_that_a_process_pool_can_take_it():
    import multiprocessing
    import pickle
    from concurrent.futures import ProcessPoolExecutor

    for keys in EVERY_KEY:
        scene = springnet.Scene(**keys)
        assert pickle.loads(pickle.dumps(scene)) == scene
    scene = springnet.Scene(size=8, tstar=1e-5, seed=3)
    spawn = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=1, mp_context=spawn) as pool:
        assert pool.submit(springnet.Scene.as_dict, scene).result() == scene.as_dict()


BAD_FLAGS = [
    (["--size", "3"], dict(size=3)),
    (["--tstar", "-1"], dict(tstar=-1.0)),
    (["--dt", "0.0007"], dict(dt=0.0007)),
    (["--noise-seed", "0"], dict(noise_seed=0)),
    (["--erate", "0"], dict(erate=0.0)),
]


@pytest.mark.parametrize("command,function,extra", [
    ("sweep", springnet.sweep, dict()),
    ("modulus", springnet.modulus, dict(seeds=2)),
    ("crosscheck", springnet.crosscheck, dict(seeds=2)),
])
def test_a_noise_seed_for_several_networks_is_refused_as_on_the_command_line(
        tmp_path, command, function, extra):
    flags = ["--seeds", "2"] if extra else []
    code, _, err = cli(command, "--size", "8", "--noise-seed", "5", *flags,
                       "--out", tmp_path / "cli")
    assert code == 2 and "--noise-seed 5" in err
    with pytest.raises(ValueError) as error:
        function(springnet.Scene(size=8, noise_seed=5), out=tmp_path / "py", **extra)
    assert str(error.value) in err
    assert not (tmp_path / "py").exists() and not (tmp_path / "cli").exists()


@pytest.mark.parametrize("flags,keys", BAD_FLAGS)
def test_bad_values_raise_the_command_line_message(tmp_path, flags, keys):
    code, _, err = cli("run", *flags, "--out", tmp_path / "cli")
    assert code == 2
    with pytest.raises(ValueError) as error:
        springnet.run(springnet.Scene(**keys), out=tmp_path / "py")
    assert str(error.value) in err
    assert not (tmp_path / "py").exists()


def test_bad_files_raise_the_command_line_message(tmp_path):
    bad_scene = tmp_path / "bad.toml"
    bad_scene.write_text("size = 8\ntstar = 'hot'\n")
    code, _, err = cli("run", "--scene", bad_scene, "--out", tmp_path / "cli")
    assert code == 2
    with pytest.raises(ValueError) as error:
        springnet.Scene.from_toml(bad_scene)
    assert str(error.value) in err and ":2:" in str(error.value)

    bad_data = tmp_path / "bad.data"
    bad_data.write_text("title\n\n2 atoms\n1 bonds\n1 atom types\n1 bond types\n")
    code, _, err = cli("run", "--network", bad_data, "--out", tmp_path / "cli")
    assert code == 2
    with pytest.raises(ValueError) as error:
        springnet.run(springnet.Scene(), network=bad_data)
    assert str(error.value) in err

    with pytest.raises(ValueError, match="dt and scheme set the same thing"):
        springnet.Scene(scheme="fast", dt=0.01)
    with pytest.raises(ValueError, match="expected `fast` or `lammps`"):
        springnet.Scene(noise="quiet")


# --- a well-behaved extension -------------------------------------------------------------


@pytest.fixture
def python_ctrl_c():
    """Python's own Ctrl-C handler, as an interactive session has it: a process started in the
    background (`make test &`) inherits SIGINT ignored, and Python then installs none."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_ctrl_c_interrupts_and_the_folder_resumes(tmp_path, python_ctrl_c):
    scene = springnet.Scene(**LONG)
    out = tmp_path / "run"
    main = threading.main_thread().ident
    sent = []

    def interrupt():
        # Once the run is under way: its trace has rows (a few ms into a run of seconds).
        trace = out / "trace.csv"
        deadline = time.perf_counter() + 60
        while time.perf_counter() < deadline:
            if trace.exists() and trace.read_text().count("\n") > 2:
                break
            time.sleep(0.01)
        sent.append(time.perf_counter())
        signal.pthread_kill(main, signal.SIGINT)

    threading.Thread(target=interrupt, daemon=True).start()
    with pytest.raises(KeyboardInterrupt):
        springnet.run(scene, out=out)
    stopped_after = time.perf_counter() - sent[0]
    assert stopped_after < 0.5, f"KeyboardInterrupt {stopped_after:.2f} s after SIGINT"
    status = json.loads((out / "status.json").read_text())
    assert status["status"] == "interrupted"
    assert (out / "checkpoint.bin").exists()
    assert not (out / "summary.json").exists()

    # The same call resumes it, to the bits of an uninterrupted run.
    with warnings.catch_warnings(record=True) as told:
        warnings.simplefilter("always")
        resumed = springnet.run(scene, out=out)
    assert any("resuming" in str(w.message) for w in told)
    assert resumed.status == "finished"
    whole = springnet.run(scene, out=tmp_path / "whole")
    assert (out / "trace.csv").read_bytes() == (tmp_path / "whole" / "trace.csv").read_bytes()
    assert (out / "broken.csv").read_bytes() == (tmp_path / "whole" / "broken.csv").read_bytes()


def interrupt_after(seconds):
    """Sends SIGINT to the main thread `seconds` from now; the list gets the time it was sent."""
    main = threading.main_thread().ident
    sent = []

    def interrupt():
        time.sleep(seconds)
        sent.append(time.perf_counter())
        signal.pthread_kill(main, signal.SIGINT)

    threading.Thread(target=interrupt, daemon=True).start()
    return sent


def test_ctrl_c_while_a_large_lattice_is_made_stops_at_once_and_writes_nothing(
        tmp_path, python_ctrl_c):
    # A million nodes: making the lattice takes far longer than the 20 ms before the signal.
    scene = springnet.Scene(size=1024, p=0.9, tstar=1e-5, max_strain=0.01)
    out = tmp_path / "run"
    sent = interrupt_after(0.02)
    with pytest.raises(KeyboardInterrupt):
        springnet.run(scene, out=out)
    stopped_after = time.perf_counter() - sent[0]
    assert stopped_after < 0.5, f"KeyboardInterrupt {stopped_after:.2f} s after SIGINT"
    assert not out.exists()


def test_ctrl_c_while_compare_reads_its_sets_stops_at_once_and_writes_nothing(
        tmp_path, python_ctrl_c):
    # Twelve networks a side of a trace row every step, about 2 s to read: copies of one run,
    # each given its own seed.
    scene = springnet.Scene(size=8, p=0.9, tstar=1e-5, thermo=1, max_strain=0.1,
                            until_failure=False, equilibrate=0.0)
    springnet.run(scene, out=tmp_path / "base")
    for side in ("a", "b"):
        for seed in range(1, 13):
            run = tmp_path / side / f"s{seed}"
            shutil.copytree(tmp_path / "base", run)
            summary = json.loads((run / "summary.json").read_text())
            summary["scene"]["seed"] = seed
            (run / "summary.json").write_text(json.dumps(summary))
    report = tmp_path / "report"
    sent = interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        springnet.compare(tmp_path / "a", tmp_path / "b", out=report)
    stopped_after = time.perf_counter() - sent[0]
    assert stopped_after < 0.5, f"KeyboardInterrupt {stopped_after:.2f} s after SIGINT"
    assert not report.exists()


def test_the_gil_is_released_while_a_run_computes():
    scene = springnet.Scene(**LONG)
    results = []
    worker = threading.Thread(target=lambda: results.append(springnet.run(scene)))
    worker.start()
    time.sleep(0.2)
    n, started = 0, time.perf_counter()
    while time.perf_counter() - started < 0.5:
        n += 1
    still_running = worker.is_alive()
    worker.join()
    assert still_running, "the run ended before the main thread could measure"
    assert n > 10_000, f"the main thread ran {n} iterations in 0.5 s"
    assert results[0].status == "finished"


def documented_functions():
    tree = ast.parse(STUBS.read_text())
    return {node.name: node for node in tree.body
            if isinstance(node, ast.FunctionDef) and not node.name.startswith("_")}


def test_help_and_stubs_name_every_argument():
    stubs = documented_functions()
    public = [name for name in dir(springnet)
              if callable(getattr(springnet, name)) and not name.startswith("_")
              and not isinstance(getattr(springnet, name), type)]
    assert set(public) == set(stubs), "functions in the module and in springnet.pyi"
    for name in public:
        function = getattr(springnet, name)
        parameters = list(inspect.signature(function).parameters)
        stub = stubs[name]
        assert [a.arg for a in stub.args.args] == parameters, name
        for parameter in parameters:
            assert parameter in function.__doc__, f"help(springnet.{name}) omits {parameter}"
    for cls in [springnet.Scene, springnet.Network, springnet.Run]:
        assert cls.__doc__ and len(cls.__doc__) > 100
    for key in scene_file_keys():
        assert key in springnet.Scene.__doc__, f"help(springnet.Scene) omits {key}"


# --- the studies, and LAMMPS from Python --------------------------------------------------

TINY = dict(size=8, erate=0.01, max_strain=0.2, equilibrate=0.0)


def test_lammps_from_python_mirrors_the_native_run_at_zero_temperature(tmp_path):
    scene = springnet.Scene(**TINY, tstar=0.0, until_failure=False)
    lammps = springnet.lammps(scene, out=tmp_path / "lammps")
    native = springnet.run(scene)
    assert lammps.summary["engine"] == "lammps"
    assert lammps.status == "finished" and lammps.positions is None
    np.testing.assert_array_equal(lammps.trace["step"], native.trace["step"])
    np.testing.assert_allclose(lammps.trace["stress"], native.trace["stress"],
                               rtol=1e-8, atol=1e-12)
    np.testing.assert_array_equal(lammps.trace["broken"], native.trace["broken"])
    assert (tmp_path / "lammps" / "in.springnet").exists()
    deck = springnet.deck(scene, tmp_path / "deck")
    assert (Path(deck) / "in.springnet").read_text() == \
        (tmp_path / "lammps" / "in.springnet").read_text()


def test_crosscheck_and_compare_from_python(tmp_path):
    scene = springnet.Scene(**TINY, tstar=1e-4, until_failure=False)
    check = springnet.crosscheck(scene, seeds=4, out=tmp_path / "xcheck")
    assert check.agree, check.verdict
    assert Path(check.report).exists()
    quantities = check.table["quantity"]
    assert len(quantities) == len(check.table["verdict"]) > 3
    assert not check.differing

    # The same two sets compared again, the other way round: the same quantities tested.
    again = springnet.compare(tmp_path / "xcheck" / "native", tmp_path / "xcheck" / "lammps",
                              out=tmp_path / "again")
    assert again.agree == check.agree
    assert list(again.table["quantity"]) == list(quantities)
    with pytest.raises(ValueError, match="at least 2 networks"):
        springnet.crosscheck(scene, seeds=1, out=tmp_path / "one")


def test_sweep_and_load_sweep(tmp_path):
    scene = springnet.Scene(**TINY, until_failure=True, scheme="fast")
    table = springnet.sweep(scene, tmp_path / "sweep", tstar=[1e-5, 1e-4], seeds=2)
    assert sorted(table["tstar"]) == [1e-5, 1e-4]
    assert list(table["n"]) == [2, 2]
    swept = springnet.load_sweep(tmp_path / "sweep")
    assert len(swept.runs) == 4 and len(swept.results["tstar"]) == 4
    assert all(run.status == "finished" for run in swept.runs)
    code = cli("sweep", "--collect", tmp_path / "sweep", "--quiet")[0]
    assert code == 0


def test_modulus_is_the_command_line_s(tmp_path):
    keys = dict(size=8, p=1.0, tstar=1e-6)
    cli_ok("modulus", "--size", 8, "--p", 1.0, "--tstar", 1e-6, "--equilibrate", 5,
           "--average", 10, "--quiet", "--out", tmp_path / "cli")
    report = springnet.modulus(springnet.Scene(**keys), equilibrate=5.0, average=10.0,
                               out=tmp_path / "py")
    expected = json.loads((tmp_path / "cli" / "modulus.json").read_text())
    assert report["youngs_modulus"] == expected["youngs_modulus"]
    assert report["gamma_mech"] == expected["gamma_mech"]
    # Uniaxial strain with x held: the full lattice's P-wave modulus 3 sqrt(3) / 4 mu, near it
    # at this low temperature.
    assert report["youngs_modulus"] == pytest.approx(3 * np.sqrt(3) / 4, rel=0.02)


# --- what a notebook hands over ----------------------------------------------------------


def test_numpy_scalars_are_scene_values():
    for size in np.array([8, 16]):
        assert springnet.Scene(size=size).as_dict()["size"] == int(size)
    assert springnet.Scene(unbreakable=np.bool_(True)).as_dict()["unbreakable"] is True
    assert springnet.Scene(tstar=np.float64(1e-5)).as_dict()["tstar"] == 1e-5
    with pytest.raises(ValueError, match="lambda and unbreakable"):
        springnet.Scene(lambda_=0.02, unbreakable=True)
    with pytest.raises(ValueError, match="lambda and lambda_"):
        springnet.Scene(**{"lambda": 0.02, "lambda_": 0.03})


def test_network_refuses_bonds_that_are_not_integers():
    xy = np.array([[0.0, 0.0], [1.0, 0.0]])
    with pytest.raises(ValueError, match="bonds: must hold integers"):
        springnet.Network(xy, np.array([[0.7, 1.9]]), (4.0, 4.0))
    with pytest.raises(ValueError, match="bond_types: must hold integers"):
        springnet.Network(xy, np.array([[0, 1]]), (4.0, 4.0), bond_types=[1.7])
    empty = springnet.Network(xy, [], (4.0, 4.0))
    assert empty.n_bonds == 0 and empty.bonds.shape == (0, 2)


def test_a_folder_run_over_holds_no_network_of_the_run_before(tmp_path):
    out = tmp_path / "run"
    springnet.run(springnet.Scene(**TINY), out=out)
    assert (out / "final.data").exists()
    cli_ok("run", "--size", 16, "--erate", 0.01, "--max-strain", 0.05, "--equilibrate", 0,
           "--quiet", "--overwrite", "--out", out)
    assert not (out / "final.data").exists()
    assert springnet.load(out).positions is None


def test_modulus_refuses_an_equilibration_that_is_not_a_time(tmp_path):
    for bad in [float("inf"), float("nan"), -5.0]:
        with pytest.raises(ValueError, match="--equilibrate"):
            springnet.modulus(springnet.Scene(size=8), average=5.0, equilibrate=bad)
        with pytest.raises(ValueError, match="--equilibrate"):
            springnet.deck(springnet.Scene(size=8), tmp_path / "deck", protocol="modulus",
                           equilibrate=bad)


def test_an_empty_column_is_nan_not_text(tmp_path):
    scene = springnet.Scene(**{**TINY, "max_strain": 0.01}, until_failure=False, scheme="fast")
    springnet.sweep(scene, tmp_path / "sweep", seeds=2)
    results = springnet.load_sweep(tmp_path / "sweep").results
    assert isinstance(results["failure_strain"], np.ndarray)
    assert np.all(np.isnan(results["failure_strain"]))


def test_network_errors_name_the_array_row():
    xy = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    with pytest.raises(ValueError, match=r"bonds\[1\]"):
        springnet.Network(xy, np.array([[0, 1], [2, 2]]), (4.0, 4.0))  # a self bond
    with pytest.raises(ValueError, match=r"bonds\[2\]: bond 3 joins atoms 2 and 1, which bond 1"):
        springnet.Network(xy, np.array([[0, 1], [1, 2], [1, 0]]), (4.0, 4.0))  # a pair twice
    with pytest.raises(ValueError, match=r"positions\[2\]"):
        springnet.Network(np.array([[0.0, 0.0], [1.0, 0.0], [np.nan, 1.0]]),
                          np.array([[0, 1]]), (4.0, 4.0))


def test_lammps_reads_the_final_network(tmp_path):
    run = springnet.run(springnet.Scene.from_toml(SMALL), out=tmp_path / "run")
    (tmp_path / "in.check").write_text(
        "units lj\ndimension 2\natom_style bond\nboundary p p p\nbond_style harmonic\n"
        "comm_modify cutoff 3.0\nread_data run/final.data\nrun 0\n"
        'print "COUNTS $(atoms) $(bonds)"\n')
    done = subprocess.run(["lmp", "-in", "in.check", "-log", "none"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    counts = [line for line in done.stdout.splitlines() if line.startswith("COUNTS")][-1]
    assert counts.split()[1:] == [str(len(run.positions)), str(len(run.bonds))]

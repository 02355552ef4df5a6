# springnet: `make run` runs the default scene, `make test` installs what is missing and tests.
CARGO ?= cargo
BIN := target/release/springnet
OUT ?= runs/default

.PHONY: all build run test lint lammps lammps-pypi python wheel slurm reference bench clean

all: build

build:
	$(CARGO) build --release

# The paper's figure 1(b) scene (L = 128, p = 0.65, T* = 1e-4, to failure), with a progress bar.
run: build
	$(BIN) run --overwrite --out $(OUT)
	@echo "outputs: $(OUT)/trace.csv, $(OUT)/broken.csv, $(OUT)/summary.json"

# Every test, the LAMMPS, OVITO and Slurm ones included, after the formatter and the linter:
# installs Debian's lammps, slurm-wlm and munge and the project's Python environment first when
# they are missing (tests/slurm.rs brings up a one-node cluster of its own); then the Python
# module's tests (python/tests) against the command line and Debian's LAMMPS.
test: lint lammps lammps-pypi python slurm
	$(CARGO) test --release
	$(CARGO) build --release --bin springnet
	$(VENV)/bin/python -m pytest -q python/tests

# Formatting (rustfmt.toml) and clippy, warnings as errors: unformatted code or a lint fails.
lint:
	@$(CARGO) fmt --version >/dev/null 2>&1 || rustup component add rustfmt
	@$(CARGO) clippy --version >/dev/null 2>&1 || rustup component add clippy
	$(CARGO) fmt --all --check
	$(CARGO) clippy --release --workspace --all-targets -- -D warnings

# Debian's LAMMPS (lmp, with Open MPI's mpirun), only if it is not there yet.
lammps:
	@if command -v lmp >/dev/null 2>&1 && command -v mpirun >/dev/null 2>&1; then \
	  echo "lmp: $$(command -v lmp)"; \
	else \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq lammps openmpi-bin; \
	fi

# Today's stable LAMMPS beside Debian's: PyPI's lammps wheel (22 Jul 2025 update 4, with MC and
# MOLECULE) and the mpich wheel whose libmpi.so.12 it needs, in a project-local virtual
# environment. Its lmp finds that library itself; the tests run it through --lmp. Only if missing.
LAMMPS_VENV ?= .lammps-venv
LAMMPS_WHEEL ?= lammps==2025.7.22.4.0
MPICH_WHEEL ?= mpich==4.3.2
lammps-pypi:
	@if [ -x $(LAMMPS_VENV)/bin/lmp ] && [ -x $(LAMMPS_VENV)/bin/mpirun ]; then \
	  echo "PyPI lmp: $(LAMMPS_VENV)/bin/lmp"; \
	else \
	  python3 -m venv $(LAMMPS_VENV) && \
	  $(LAMMPS_VENV)/bin/pip install --quiet --disable-pip-version-check '$(LAMMPS_WHEEL)' '$(MPICH_WHEEL)' && \
	  echo "" | $(LAMMPS_VENV)/bin/lmp -log none | head -1; \
	fi

# The project's Python environment .venv/ (created when missing, from PyPI: OVITO, which
# tests/ovito_cli.rs drives, and maturin, numpy and pytest), and the springnet Python module
# (python/, PyO3) built into it by maturin, in the same target folder and release profile as the
# command line. Use it with `.venv/bin/python -c "import springnet"`.
VENV ?= .venv
OVITO_WHEEL ?= ovito==3.17.2
PY_TOOLS ?= 'maturin>=1.5,<2' numpy pytest
python:
	@if $(VENV)/bin/python -c "import ovito, numpy, pytest" >/dev/null 2>&1 && [ -x $(VENV)/bin/maturin ]; then \
	  echo "OVITO: $$($(VENV)/bin/python -c 'import ovito; print(ovito.version_string)')"; \
	else \
	  python3 -m venv $(VENV) && \
	  $(VENV)/bin/pip install --quiet --disable-pip-version-check '$(OVITO_WHEEL)' $(PY_TOOLS); \
	fi
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release --quiet -m python/Cargo.toml

# A wheel of the Python module for another environment (abi3: CPython 3.9 and later), in
# target/wheels/.
wheel: python
	$(VENV)/bin/maturin build --release -m python/Cargo.toml

# Debian's Slurm (slurmctld, slurmd, sbatch) and munge, only if they are not there yet.
slurm:
	@if command -v sbatch >/dev/null 2>&1 && command -v slurmd >/dev/null 2>&1 && command -v munged >/dev/null 2>&1; then \
	  echo "sbatch: $$(command -v sbatch)"; \
	else \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq slurm-wlm munge; \
	fi

# Regenerates reference_data/ from LAMMPS (see reference_data/README.md).
reference: build lammps
	bash reference_data/regenerate.sh

# Native against LAMMPS on the same decks (L = 32 ... 1024; writes docs/performance.md), then
# the kernel micro-benchmarks. Measures, asserts nothing. SIZES=32,64,128 for a quick look.
SIZES ?= 32,64,128,256,512,1024
bench: build lammps
	$(BIN) bench --sizes $(SIZES)
	$(CARGO) bench --bench kernels

clean:
	$(CARGO) clean

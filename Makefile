# `make test`: the Rust tests, then the Python package's (CI runs exactly this, .ci/run).
#
# The Python tests run in a virtual environment of their own, .venv-test, made on the first
# run: pip builds the package from python/ (fetching maturin, its build backend) and installs it
# with its test extras from PyPI, then pytest runs python/tests. For the tests the extension is
# built in the dev profile in the workspace's target/, where `cargo test` just built its
# dependencies; `pip install ./python` alone builds the release profile. The Python tests compare with target/debug/octcd, which `cargo test` built.

PYTHON ?= python3
VENV := .venv-test
PY := $(VENV)/bin/python

.PHONY: test test-rust test-python

test: test-rust test-python

# The whole workspace, so that the dependencies are built with the features the extension
# needs too (and pip's build below finds them); the extension itself has no Rust tests.
test-rust:
	cargo test --workspace

$(PY):
	$(PYTHON) -m venv $(VENV)

# The package with its test extras, then the package again, rebuilt (cargo finds it up to
# date on a first run), so that a rerun in the same .venv-test tests the current sources.
test-python: $(PY)
	MATURIN_PEP517_ARGS="--profile dev" $(PY) -m pip install --quiet "./python[test]"
	MATURIN_PEP517_ARGS="--profile dev" $(PY) -m pip install --quiet --force-reinstall --no-deps ./python
	$(PY) -m pytest -q python/tests

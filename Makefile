# `make test`: the Rust tests, then the Python package's (CI runs exactly this, .ci/run).
#
# The Python tests run in a virtual environment of their own, .venv-test, made on the first
# run. Its test extras (python/pyproject.toml, `test`) are installed from PyPI while cargo
# builds and runs the Rust tests; then pip builds the package from python/ (fetching maturin,
# its build backend) and pytest runs python/tests. For the tests the extension is built in the
# dev profile in the workspace's target/, where `cargo test --workspace` has just built octcd
# and every dependency with the same features: PyO3, numpy and the extension's crate are compiled.
# `pip install ./python` alone builds the release profile. ruff (pyflakes and pycodestyle) and
# mypy check the package, then the Python tests compare with target/debug/octcd (OCTCD_BIN: never
# a stale release build). Needs Python 3.11 or
# later (tomllib reads the extras) with venv and pip.

PYTHON ?= python3
VENV := .venv-test
PY := $(VENV)/bin/python
EXTRAS := import tomllib; print(" ".join(tomllib.load(open("python/pyproject.toml", "rb"))["project"]["optional-dependencies"]["test"]))

.PHONY: test test-rust test-python python-deps

test:
	$(MAKE) --no-print-directory -j2 test-rust python-deps
	$(MAKE) --no-print-directory test-python

# The whole workspace, so that the dependencies are built with the features the extension
# asks for too; the extension itself has no Rust tests.
test-rust:
	cargo test --workspace

$(PY):
	$(PYTHON) -m venv $(VENV)

# The test extras and the build backend, so that the package's build needs no isolated
# environment of its own.
python-deps: $(PY)
	$(PY) -m pip install --quiet "maturin>=1.16,<2" $$($(PY) -c '$(EXTRAS)')

# The extension's build reuses octcd and every dependency `cargo test --workspace` built (the
# dev profile, the same features, Cargo.toml's build-override): PyO3, numpy and the extension's
# own crate are compiled, in about 30 s.
test-python: $(PY)
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" MATURIN_PEP517_ARGS="--profile dev" \
		$(PY) -m pip install --quiet --force-reinstall --no-deps --no-build-isolation ./python
	$(PY) -m ruff check python/octcd
	$(PY) -m mypy --config-file python/pyproject.toml python/octcd
	OCTCD_BIN="$(CURDIR)/target/debug/octcd" $(PY) -m pytest -q python/tests

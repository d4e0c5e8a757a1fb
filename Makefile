# The two commands a user needs: `make demo` (the main job) and `make test`. Both set up first.
SHELL := /bin/bash
PY := .venv/bin/python

.PHONY: setup setup-test demo test test-unit test-ros bench clean

setup:
	@bash tools/setup.sh

demo: setup
	@$(PY) -m overt_attention.cli demo

# The tests also need Debian's chromium and the live view's rerun-sdk: `setup.sh --test` adds them.
setup-test:
	@bash tools/setup.sh --test

test: setup-test
	@$(PY) -m pytest -q -p no:cacheprovider tests

test-unit: setup
	@$(PY) -m pytest -q -p no:cacheprovider tests/unit

test-ros: setup-test
	@$(PY) -m pytest -q -p no:cacheprovider tests/ros

bench: setup
	@for b in bench/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf build output

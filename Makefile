# The two commands a user needs: `make demo` (the main job) and `make test`. Both set up first.
SHELL := /bin/bash
PY := .venv/bin/python

.PHONY: setup setup-test demo test test-unit test-ros bench bench-strict clean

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

# Every benchmark to the end, one table (output/bench/results.{json,md}); a missed target is a row,
# not a failure. bench-strict: the same, exit 1 when a target is missed.
bench: setup
	@$(PY) bench/run_suite.py

bench-strict: setup
	@$(PY) bench/run_suite.py --strict

clean:
	rm -rf build output

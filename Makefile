# The two commands a newcomer needs: `make demo` and `make test`. Both run `make setup` first,
# which installs what is missing and does nothing when everything is already there.
PY := /usr/bin/python3
export WM_PROJECT_DIR := /usr/share/openfoam

.PHONY: setup test demo plots bench

setup:
	bash tools/setup.sh

test: setup
	$(PY) -m pytest -q -n 2 --dist loadgroup --durations=15 tests

demo: setup
	$(PY) -m studies.runner run yade_scripts/cable_load_test.table -e local -j 2 --out results
	$(PY) -m studies.plot_cable_test results/cable_load_test_cable2.h5 results/cable_load_test_cable3.h5 \
		results/cable_load_test_cable5.h5 results/group3_cable_profiles.png

bench: setup
	$(PY) -m bench.run_all

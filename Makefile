# Two entry points for a fresh machine (nothing installed by hand):
#   make demo   set up .venv, run the main job
#   make test   set up .venv, run the tests
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out

.PHONY: setup setup-test test demo figures clean
# setup: what the main job needs (requirements.txt); setup-test adds the test tools
# (requirements-test.txt: linters, colcon, rosbags, and the MAVLink interop tools
# MAVProxy and mavsdk, which pull opencv and vtk).
setup: $(VENV)/.installed

setup-test: $(VENV)/.installed-test

$(VENV)/.installed: requirements.txt setup.py
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps -e .
	touch $@

$(VENV)/.installed-test: $(VENV)/.installed requirements-test.txt
	$(PY) -m pip install --quiet -r requirements-test.txt
	touch $@

test: setup-test
	$(PY) -m pytest -q test

demo: setup
	$(VENV)/bin/p15035 figures --out $(OUT)/figures
	$(VENV)/bin/p15035 simulate --law dsmc --estimator true --out $(OUT)/dsmc --json
	$(PY) -m p15035_autopilot.runners.closed_loop --out $(OUT)/closed_loop

figures: setup
	$(VENV)/bin/p15035 figures --out $(OUT)/figures

clean:
	rm -rf $(OUT) build install log *.egg-info

# MAVLink loop as four processes: sim_vehicle <-> MAVLink 2 (UDP, signed) <-> mavlink_bridge
# <-> ROS 2 <-> controller + reference; report and CSV in $(OUT)/mavlink.
.PHONY: mavlink-demo
mavlink-demo: setup
	$(PY) -m p15035_autopilot.runners.mavlink_demo --duration-s 45 --out $(OUT)/mavlink

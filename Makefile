# Two entry points for a fresh machine (nothing installed by hand):
#   make demo   set up .venv, run the main job
#   make test   set up .venv, run the tests
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out

.PHONY: setup test demo figures clean
setup: $(VENV)/.installed

$(VENV)/.installed: requirements.txt requirements-test.txt setup.py
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements-test.txt
	$(PY) -m pip install --quiet --no-deps -e .
	touch $@

test: setup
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

# The JSBSim flying wing (issue 10): identification flight, identify, then jsbsim_sim,
# reference and controller as three processes over DDS (lockstep, MCAP in $(OUT)/flight).
.PHONY: flight-demo
flight-demo: setup
	$(VENV)/bin/p15035 fly --law pid --excite prbs --duration-s 300 --out $(OUT)/flight/ident-flight --no-figures
	$(VENV)/bin/p15035 identify --log $(OUT)/flight/ident-flight/trajectory.csv --out $(OUT)/flight/model.yaml
	$(PY) -m p15035_autopilot.runners.flight_demo --model $(OUT)/flight/model.yaml --out $(OUT)/flight/ros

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
setup: $(VENV)/.installed interfaces compile

# The editable install leaves the sources uncompiled, and with PYTHONDONTWRITEBYTECODE
# (or a read-only tree) every command compiled its 50-odd modules again: 0.07-0.1 s of
# each `p15035 fly` (issue 19). compileall writes only what is missing or stale.
.PHONY: compile
compile: $(VENV)/.installed
	$(PY) -m compileall -q p15035_autopilot msg_adapters > /dev/null

setup-test: setup $(VENV)/.installed-test

$(VENV)/.installed: requirements.txt setup.py
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -r requirements.txt
	$(PY) -m pip install --quiet --no-deps -e .
	touch $@

# The package's own messages (interfaces/p15035_msgs: LateralStatus on /lateral_status)
# and PX4's three that px4_bridge speaks (interfaces/px4_msgs), built with colcon and
# rosidl from the index's wheels into the venv itself, so that no environment variable is
# needed afterwards (cmake >= 3.19, a C/C++ compiler, make). A failed build is reported
# in one line and does not fail setup: the package then runs on its stamped standard
# types alone, without px4_bridge (docs/ros.md, "p15035_msgs"; docs/mavlink.md).
.PHONY: interfaces
interfaces: $(VENV)/.interfaces

$(VENV)/.interfaces: $(VENV)/.installed requirements-interfaces.txt tools/build_interfaces.sh \
		$(wildcard interfaces/*/package.xml interfaces/*/CMakeLists.txt interfaces/*/msg/*.msg)
	$(PY) -m pip install --quiet -r requirements-interfaces.txt
	if BUILD_DIR=$(VENV)/interfaces.build bash tools/build_interfaces.sh $(VENV) interfaces \
		$(VENV) > $(VENV)/interfaces.log 2>&1; then touch $@; \
	else echo "interfaces not all built (see $(VENV)/interfaces.log): without p15035_msgs" \
		"no /lateral_status, without px4_msgs no px4_bridge"; fi

$(VENV)/.installed-test: $(VENV)/.installed requirements-test.txt
	$(PY) -m pip install --quiet -r requirements-test.txt
	touch $@

test: setup-test
	$(PY) -m pytest -q test

demo: setup
	$(VENV)/bin/p15035 figures --out $(OUT)/figures
	$(VENV)/bin/p15035 simulate --law dsmc --estimator true --out $(OUT)/dsmc --json
	$(PY) -m p15035_autopilot.cli.closed_loop --out $(OUT)/closed_loop

figures: setup
	$(VENV)/bin/p15035 figures --out $(OUT)/figures

clean:
	rm -rf $(OUT) build install log *.egg-info

# MAVLink loop as four processes: sim_vehicle <-> MAVLink 2 (UDP, signed) <-> mavlink_bridge
# <-> ROS 2 <-> controller + reference; report and CSV in $(OUT)/mavlink.
.PHONY: mavlink-demo
mavlink-demo: setup
	$(PY) -m p15035_autopilot.cli.mavlink_demo --duration-s 45 --out $(OUT)/mavlink

# The JSBSim flying wing (issue 10): identification flight, identify, then jsbsim_sim,
# reference and controller as three processes over DDS (lockstep, MCAP in $(OUT)/flight).
.PHONY: flight-demo
flight-demo: setup
	$(VENV)/bin/p15035 fly --law pid --excite prbs --duration-s 300 --out $(OUT)/flight/ident-flight --no-figures
	$(VENV)/bin/p15035 identify --log $(OUT)/flight/ident-flight/trajectory.csv --out $(OUT)/flight/model.yaml
	$(PY) -m p15035_autopilot.cli.flight_demo --model $(OUT)/flight/model.yaml --out $(OUT)/flight/ros

# The integrator's path on the JSBSim X8 (issue 21): identification flight and identify at
# RATE_HZ, then sim_vehicle --plant jsbsim <-> signed MAVLink 2 <-> mavlink_bridge <-> ROS 2
# <-> controller + reference in real time, and the same flight through p15035 fly; exits
# non-zero unless every process exits 0 and the roll RMS is within 15 % of fly's.
RATE_HZ ?= 5
.PHONY: mavlink-flight-demo
mavlink-flight-demo: setup
	$(VENV)/bin/p15035 fly --law pid --excite prbs --duration-s 300 --rate-hz $(RATE_HZ) --out $(OUT)/mavlink-flight/ident-flight --no-figures
	$(VENV)/bin/p15035 identify --log $(OUT)/mavlink-flight/ident-flight/trajectory.csv --rate-hz $(RATE_HZ) --out $(OUT)/mavlink-flight/model.yaml
	$(PY) -m p15035_autopilot.cli.mavlink_flight_demo --model $(OUT)/mavlink-flight/model.yaml --out $(OUT)/mavlink-flight/chain

# The robustness study (issue 11, docs/study.md): tune every law on the robust set's
# training draws (seed 15035), evaluate on held-out draws (seed 4242) with the paper's
# parameters and with the tuned ones, score the tuned laws on the harder sets, and write
# the tables into docs/study.md. `make study TUNE=1` also re-tunes config/tuned/robust (~4 min).
STUDY_LAWS ?= dsmc,mrsmc,dsmc-de,pid,lqr,dsmc-kf,dsmc-hold
HARDER ?= turbulence_matched_light turbulence_matched_moderate turbulence_unmatched_light turbulence_unmatched_moderate actuator measurement_delay everything
.PHONY: study
study: setup
	mkdir -p $(OUT)/study
	if [ -n "$(TUNE)" ]; then $(VENV)/bin/p15035 tune --scenario config/scenarios/robust.yaml --laws $(STUDY_LAWS) --budget 600 --out config/tuned/robust --json > $(OUT)/tune.json; fi
	$(VENV)/bin/p15035 montecarlo --scenario config/scenarios/robust.yaml --runs 1000 --seed 4242 --laws $(STUDY_LAWS) --out $(OUT)/study/paper --json > $(OUT)/study/paper.json
	$(VENV)/bin/p15035 montecarlo --scenario config/scenarios/robust.yaml --runs 1000 --seed 4242 --params config/tuned/robust --laws $(STUDY_LAWS) --out $(OUT)/study/tuned --figures --json > $(OUT)/study/tuned.json
	for s in $(HARDER); do $(VENV)/bin/p15035 montecarlo --scenario config/scenarios/$$s.yaml --runs 1000 --params config/tuned/robust --laws $(STUDY_LAWS) --out $(OUT)/study/$$s --json > $(OUT)/study/$$s.json || exit 1; done
	$(PY) tools/study_table.py --tuned $(OUT)/study/tuned.json --paper $(OUT)/study/paper.json $(foreach s,$(HARDER),--scenario $(s)=$(OUT)/study/$(s).json)

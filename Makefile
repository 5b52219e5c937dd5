# sma-beam-mpc: `make demo` runs the main job, `make test` builds and runs every test.
# Both set up everything first (tools/setup-env.sh) and skip what is already up to date.
SHELL := /bin/bash
.DEFAULT_GOAL := help
.DELETE_ON_ERROR:

# DDS discovery stays on loopback unless the caller chose otherwise.
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST

IN_ENV := tools/in-env.sh
SETUP_STAMP := .venv/.sma-setup
# The upstream launch and ros2cli sources, where the workplace provides them (apt Jazzy has them).
ROS2_TOOLS_SRC := ../shared/ros2-tools
ROS2_TOOLS := .ros2-tools
ROS2_TOOLS_STAMP := $(if $(wildcard $(ROS2_TOOLS_SRC)/build.sh),$(ROS2_TOOLS)/.sma-built,)
BUILD_STAMP := install/.sma-built
COLCON_PATHS := --base-paths src tests
PACKAGE_FILES := $(shell find src tests -type f \
	-not -path '*/__pycache__/*' -not -path '*/.pytest_cache/*' -not -path '*/.mypy_cache/*' \
	-not -path '*/.ruff_cache/*' -not -path '*/.hypothesis/*' -not -name '*.pyc')

.PHONY: help setup build demo test clean

help:
	@echo "make demo   set up, build, and run the paper-simulation scenario (bags + report in runs/)"
	@echo "make test   set up, build, and run every test (colcon test + colcon test-result)"
	@echo "make build  set up and build the workspace only"
	@echo "make clean  remove build/, install/, log/ (keeps .venv)"

$(SETUP_STAMP): requirements/ros-jazzy-pypi.txt requirements/python.txt tools/setup-env.sh
	tools/setup-env.sh

setup: $(SETUP_STAMP) $(ROS2_TOOLS_STAMP)

# ros2 launch/lifecycle/param/topic and launch_testing, built from ../shared/ros2-tools when it exists.
$(ROS2_TOOLS)/.sma-built: $(SETUP_STAMP) $(wildcard $(ROS2_TOOLS_SRC)/*)
	$(IN_ENV) $(ROS2_TOOLS_SRC)/build.sh $(ROS2_TOOLS)
	touch $@

$(BUILD_STAMP): $(SETUP_STAMP) $(ROS2_TOOLS_STAMP) $(PACKAGE_FILES)
	$(IN_ENV) colcon build $(COLCON_PATHS) --event-handlers console_cohesion- summary+
	touch $@

build: $(BUILD_STAMP)

demo: $(BUILD_STAMP)
	$(IN_ENV) sma run paper-simulation

test: $(BUILD_STAMP)
	rm -rf build/*/test_results build/*/Testing build/*/pytest.xml
	# One package at a time: the system tests run real graphs and must not starve for CPU.
	$(IN_ENV) colcon test $(COLCON_PATHS) --executor sequential --event-handlers console_direct- summary+ \
		--pytest-args -p no:cacheprovider
	$(IN_ENV) tools/check-test-results.sh

clean:
	rm -rf build install log

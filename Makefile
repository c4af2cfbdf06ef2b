# The two commands of the README's quick start:
#   make reproduce   set up, then reproduce the paper (quick run) into results/
#   make test        set up, then run every test (lint, C core, MCU proof/bench, fuzz, Python)
PYTHON ?= python3

.PHONY: setup reproduce test

setup:
	bash scripts/setup.sh

reproduce: setup
	cfql reproduce --quick --out results

test: setup
	bash scripts/test-all.sh

# colony — make setup | run | test | bench | sweep | lint | clean
SHELL := /bin/bash
PY := .venv/bin/python
STAMP := .venv/.installed-$(shell sha1sum pyproject.toml | cut -c1-12)
APT_PACKAGES := libllvm19 libusb-1.0-0 chromium
CORES ?= 2
RUN ?= default
SWEEP ?= failures

.PHONY: setup run test bench sweep lint clean

setup: $(STAMP)
	@missing=""; for p in $(APT_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "apt-get install:$$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi

$(STAMP): pyproject.toml
	test -x $(PY) || python3.11 -m venv .venv
	$(PY) -m pip install -q --upgrade pip
	# torch first, pinned: pip takes the CPU build on this machine's disk.
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -e '.[dev]'
	rm -f .venv/.installed-* && touch $(STAMP)

run: setup
	source .venv/bin/activate && snakemake --cores $(CORES) --configfile configs/$(RUN).yaml

test: setup
	source .venv/bin/activate && pytest -q

sweep: setup
	source .venv/bin/activate && colony sweep --config configs/$(SWEEP).yaml --cores $(CORES)

bench: setup
	source .venv/bin/activate && python -m bench.run

lint: setup
	.venv/bin/ruff check pipeline tests bench

clean:
	rm -rf results renders/*/ reports/*/ .snakemake

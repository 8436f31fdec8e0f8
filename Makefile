# Two entry points: `make demo` and `make test`. Both set up .venv on a fresh machine.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test venv bench browser gl-libs clean

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -c constraints.txt -e ".[test,cluster]"
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m raildyn.demo

# The HTML report is tested in a real headless Chromium (Debian's package, driven by
# Playwright; never `playwright install`). Installed here when we may; else that test skips.
browser:
	@if [ ! -x /usr/bin/chromium ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing Chromium for the report test (apt-get)"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; \
	  else echo "note: no Chromium and no root: the HTML report browser test will be skipped"; fi; \
	fi

# Exudyn (the multibody peer check, tests/peer) links libGL and libX11 even when run headless.
gl-libs:
	@if ! ldconfig -p 2>/dev/null | grep -q 'libGL\.so\.1'; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing libGL/libX11 for Exudyn (apt-get)"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libgl1 libx11-6 >/dev/null; \
	  else echo "note: no libGL.so.1 and no root: tests/peer cannot import exudyn"; fi; \
	fi

test: $(STAMP) browser gl-libs
	MPLBACKEND=Agg $(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py all --json

clean:
	rm -rf $(VENV) out

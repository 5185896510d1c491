# make demo: set up (on a fresh machine too) and run the main job on the bundled default.
# make test: set up and run the test suite.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-all bench setup browser clean

setup: $(STAMP)

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt -e '.[dev,ray]'
	@$(MAKE) --no-print-directory browser
	touch $(STAMP)

# Debian's chromium, for the test that opens the HTML report in a real browser.
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null 2>&1 \
	      || echo "chromium could not be installed; the report's browser check will be skipped"; \
	  else echo "chromium is not installed (needs root and apt-get); the report's browser check will be skipped"; fi; }

demo: $(STAMP)
	$(BIN)/planargait demo --out demo_out

test: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow" --durations=15

test-all: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	@for script in $(filter-out benchmarks/time_to_walker.py,$(wildcard benchmarks/*.py)); do echo "== $$script"; $(BIN)/python $$script || exit 1; done

clean:
	rm -rf $(VENV) demo_out .pytest_cache .hypothesis

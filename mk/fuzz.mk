# mk/fuzz.mk - the differential fuzzing campaign (docs/fuzz.md).
#
#   make fuzz                     10 minutes, one worker per core, seed 0
#   make fuzz FUZZ_TIME=60 JOBS=1 SEED=7
#
# Results: reports/fuzz/summary.json, reports/fuzz/observed_ranges.json; failures under
# fuzz/failures/<id>/ (inputs JSON, a pytest regression test, a plot).  The CI profile of the
# same fuzzer is tests/test_fuzz.py (part of make test).
FUZZ_TIME ?= 600
JOBS ?= $(shell nproc)
SEED ?= 0
FUZZ_WORLDS ?= 512

fuzz: $(SETUP_STAMP) build binding ## differential fuzzing vs the mpmath reference (FUZZ_TIME=600 s, JOBS=, SEED=)
	@$(PY) -m fuzz.campaign --time $(FUZZ_TIME) --jobs $(JOBS) --seed $(SEED) --worlds $(FUZZ_WORLDS) $(CFG_PAIRS)
.PHONY: fuzz

# The figures of docs/fuzz.md (Fig. 10.1-10.4 and 11.3/11.4 analogues), committed under docs/img/.
fuzz-figures: $(SETUP_STAMP) build binding ## EKF sigma over square drives, VFH+ goal approaches -> docs/img/fuzz_*.png
	@$(PY) -m fuzz.figures --out docs/img
.PHONY: fuzz-figures

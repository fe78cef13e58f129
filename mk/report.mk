# mk/report.mk - the overflow report and the Q-format what-if sweep (docs/report.md).
#
#   make report                                   reports/overflow.{md,html,json} of this configuration
#   make report SWEEP="Q_COV=20:28:4 Q_POS=20,24,28 ANGLE_UNIT=deg"
#   make report SWEEP="..." SHARD=2/3             one CI machine's part; parts merge in reports/sweep/
#   make report BASELINE=reports/old.json         (or BASELINE=<git ref>): marks what changed
#
# It runs `make prove` and a bounded `make fuzz` first when their results are missing.  A
# sweep runs per configuration the proofs of the swept class and a bounded fuzz, under
# nice -n 15, SWEEP_JOBS configurations at a time (default 1), cached in build/report/sweep/.
REPORT_FUZZ_TIME ?= 60
SWEEP_JOBS ?= 1
SWEEP_PROVE_JOBS ?= 1
SWEEP_FUZZ_TICKS ?= 1500
SWEEP_FUZZ_WORLDS ?= 64

report: $(SETUP_STAMP) $(CFG_HDR) ## overflow report reports/overflow.{md,html,json} (SWEEP=, SHARD=i/N, BASELINE=)
	@if [ -z "$$(ls $(CFG_DIR)/proofs/*/*/*/result.json 2>/dev/null)" ] && \
	    ! grep -qs '"configuration": "$(CFG_NAME)"' reports/prove/summary.json; then \
	  echo "report: no proof results of $(CFG_NAME): running make prove"; \
	  $(MAKE) --no-print-directory prove $(CFG_PAIRS) || echo "report: make prove reported failures (they are in the report)"; fi
	@if ! grep -qs '"config": "$(CFG_NAME)"' reports/fuzz/summary.json; then \
	  echo "report: no fuzz results: running a bounded make fuzz (FUZZ_TIME=$(REPORT_FUZZ_TIME))"; \
	  $(MAKE) --no-print-directory fuzz FUZZ_TIME=$(REPORT_FUZZ_TIME) JOBS=1 $(CFG_PAIRS) || echo "report: make fuzz reported failures"; fi
	@$(PY) -m report $(if $(SWEEP),--sweep '$(SWEEP)') $(if $(SHARD),--shard $(SHARD)) \
	  $(if $(BASELINE),--baseline '$(BASELINE)') --sweep-jobs $(SWEEP_JOBS) --prove-jobs $(SWEEP_PROVE_JOBS) \
	  --fuzz-ticks $(SWEEP_FUZZ_TICKS) --fuzz-worlds $(SWEEP_FUZZ_WORLDS) $(CFG_PAIRS)
.PHONY: report

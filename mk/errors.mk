# mk/errors.mk - the module-versus-reference error table (docs/errors.md, tools/errors.py).
#
#   make errors                       the default configuration: docs/errors.md, docs/img/errors_ratio.png
#   make errors Q_COV=28              another configuration (written to reports/errors/<cfg>.md,
#                                     so the checked-in table stays the default one)
#   make errors ERRORS_SCALE=0.1      fewer inputs (a smoke run)
#
# Deterministic (hypothesis derandomize), under nice -n 15; about 2 minutes on 2 cores.
ERRORS_SCALE ?= 1

errors: $(SETUP_STAMP) build binding ## error table firmware vs reference: docs/errors.md (ERRORS_SCALE=1)
	@nice -n 15 $(PY) tools/errors.py --scale $(ERRORS_SCALE) $(CFG_PAIRS) \
	  $(if $(CFG_PAIRS),--out reports/errors/$(CFG_NAME).md)
.PHONY: errors

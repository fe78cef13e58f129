# A P A^T (4.8) with the Jacobian of 10.11, generated straight-line code: within COV_PRED.
FUNCTION = cov_propagate
SOURCES = matrix_gen.c cov.c
UNWIND = 10
include ../../Makefile.common

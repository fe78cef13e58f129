# cov_sat_diag: any 64-bit value saturated into the covariance invariant, unchanged when inside.
FUNCTION = cov_sat_diag
SOURCES = cov.c
UNWIND = 10
include ../../Makefile.common

# cov_sat_off: any 64-bit value saturated into the covariance invariant, unchanged when inside.
FUNCTION = cov_sat_off
SOURCES = cov.c
UNWIND = 10
include ../../Makefile.common

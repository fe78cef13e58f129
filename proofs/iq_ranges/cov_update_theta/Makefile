# The covariance update of a scalar theta correction (4.11): P - K P_i. saturated into COV_OK.
FUNCTION = cov_update_theta
USES = cov_sat_diag cov_sat_off
SOURCES = matrix_gen.c cov.c
UNWIND = 10
include ../../Makefile.common

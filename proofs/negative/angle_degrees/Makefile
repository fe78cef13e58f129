# NEGATIVE: the thesis's angles in degrees in IQ24 (10.7).  The normalised heading range
# [0, 360) does not fit IQ24's [-128, 128): CBMC must find a heading beyond 128 deg.
FUNCTION = ekf_predict_state
SOURCES = ekf.c cov.c matrix_gen.c angle.c iqmath.c odometry.c
UNWIND = 10
PROOF_CFG = ANGLE_UNIT=deg
EXPECT = fail
EXPECT_PROPERTY = conversion|overflow
include ../../Makefile.common

# NEGATIVE: angle_add summing the two normalised headings in 32 bits.  At IQ24 a sum of
# two headings below 2 pi (< 8) fits; at Q_ANGLE = 28 a heading is up to 2 pi * 2^28 =
# 1.69e9 and the sum of two overflows int32: the hazard of raising a Q format without
# widening the sums that use it.
FUNCTION = angle_add
SOURCES = angle.c iqmath.c
UNWIND = 10
PROOF_CFG = Q_ANGLE=28
EXPECT = fail
EXPECT_PROPERTY = overflow
include ../../Makefile.common

# floor(sqrt(m)) bit by bit (cov.c, the guard's rare case): the result < 2^31 for every 64-bit m (ENSURES_BITS: WP's hypothesis).
FUNCTION = cov_isqrt_floor
SOURCES = cov.c
UNWIND = 33
include ../../Makefile.common

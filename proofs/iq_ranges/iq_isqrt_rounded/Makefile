# isqrt_rounded (iqmath.c, static): r <= round(sqrt(2^63)) for every m <= 2^63, and r < 2^31
# for m < 2^61 (iq_sqrt's cast), bit-precisely (ENSURES_BITS: WP's hypotheses).
FUNCTION = isqrt_rounded
INCLUDED_SOURCES = iqmath.c
UNWIND = 33
include ../../Makefile.common

# mul_q63 (iqmath.c, static): floor(a b / 2^63) <= min(a, b) for Q63 values a, b <= 1, the
# bound that keeps the sine and cosine kernels' Horner steps in range.
FUNCTION = mul_q63
INCLUDED_SOURCES = iqmath.c
include ../../Makefile.common

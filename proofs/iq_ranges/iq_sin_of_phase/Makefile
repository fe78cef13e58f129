# sin_of_phase (iqmath.c, static): for any phase and any format 1..30, the rounded sine is in
# [-1, 1]; the kernels' Q63 products by the contract of mul_q63.
FUNCTION = sin_of_phase
USES = mul_q63
UNWIND = 12
INCLUDED_SOURCES = iqmath.c
OBJECT_BITS = 12
include ../../Makefile.common

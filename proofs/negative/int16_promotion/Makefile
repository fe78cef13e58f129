# NEGATIVE, LP32 only: a radio field read as (p[b] << 16) | (p[b + 1] << 8) | p[b + 2]
# without widening the bytes first.  With a 32-bit int (LP64) that is correct; with the
# C28x's 16-bit int the byte promotes to a 16-bit int and the shifts overflow.  CBMC must
# fail under --LP32 and pass under LP64: the hazard a 64-bit host hides.
FUNCTION = radio_parse
SOURCES = radio.c
UNWIND = 10
EXPECT = fail
EXPECT_lp64 = pass
EXPECT_PROPERTY = shift|overflow
include ../../Makefile.common

# One pair of the minors' guard (cov.c): the entry moves only toward 0, and not at all when its 2x2 minor is >= 0 (the minor after it: ENSURES_WP, frama-c/wp-cov).
FUNCTION = cov_minor_guarded
USES = cov_isqrt_floor
SOURCES = cov.c
UNWIND = 10
include ../../Makefile.common

# radio_stats_init.
FUNCTION = radio_stats_init
SOURCES = radio.c
UNWIND = 10
include ../../Makefile.common

# Input validation: any 72-bit packet gives a command with every field in range, or a reason and no change.
FUNCTION = radio_parse
SOURCES = radio.c
UNWIND = 10
include ../../Makefile.common

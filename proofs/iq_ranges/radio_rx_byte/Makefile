# The Manchester/start-byte receiver: memory-safe and constant work for any byte.
FUNCTION = radio_rx_byte
SOURCES = radio.c
UNWIND = 10
include ../../Makefile.common

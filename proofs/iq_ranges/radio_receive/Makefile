# radio_receive: any byte, decoded, parsed and counted; a rejection leaves the command unchanged.
FUNCTION = radio_receive
USES = radio_rx_byte radio_parse
SOURCES = radio.c
UNWIND = 24
include ../../Makefile.common

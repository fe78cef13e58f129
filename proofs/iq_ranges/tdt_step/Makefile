# Turn-drive-turn (11.2): a delta-angle command within its ranges.
FUNCTION = tdt_step
USES = rad_diff drive_speed_law iq_div
SOURCES = drive.c angle.c iqmath.c
UNWIND = 10
include ../../Makefile.common

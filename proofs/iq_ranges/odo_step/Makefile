# odo_step: the configured model.
FUNCTION = odo_step
USES = odo_step_segment odo_step_arc
SOURCES = odometry.c
UNWIND = 10
include ../../Makefile.common

# The motion stage of the tick: for any encoder and accelerometer words, FW_OK is kept and the odometry step handed to the EKF satisfies its precondition.
FUNCTION = fw_sense_motion
USES = odo_update coll_update
SOURCES = control.c
UNWIND = 10
OBJECT_BITS = 12
include ../../Makefile.common

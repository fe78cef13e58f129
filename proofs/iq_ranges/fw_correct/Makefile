# The correction stage of the tick: for any compass and local-vision words and any validated global-vision fix, FW_OK is kept.
FUNCTION = fw_correct
USES = sensor_compass ekf_correct_compass sensor_pose lat_compensate ekf_correct_pose
SOURCES = control.c
UNWIND = 10
OBJECT_BITS = 12
include ../../Makefile.common

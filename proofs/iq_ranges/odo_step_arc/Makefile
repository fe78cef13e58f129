# The odometry step, arc model (3.1): increments within their ranges.
FUNCTION = odo_step_arc
USES = odo_wheel_distance angle_to_rad
SOURCES = odometry.c angle.c
UNWIND = 10
include ../../Makefile.common

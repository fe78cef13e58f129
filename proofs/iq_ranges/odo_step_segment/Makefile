# The odometry step, straight-segment model (3.2): increments within their ranges.
FUNCTION = odo_step_segment
USES = odo_wheel_distance angle_sincos
SOURCES = odometry.c angle.c
UNWIND = 10
include ../../Makefile.common

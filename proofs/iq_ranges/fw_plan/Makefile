# The planning stage of the tick: from any state in FW_OK, the distances handed to the behaviour are within PLAN_DIST.
FUNCTION = fw_plan
USES = bhv_goal angle_to_rad vfh_evaluate iq_mag iq_atan2
SOURCES = control.c
UNWIND = 10
OBJECT_BITS = 12
include ../../Makefile.common

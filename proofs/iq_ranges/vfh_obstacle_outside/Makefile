# obstacle_outside (vfh.c, static): one obstacle outside its disc, any displacement on the pose rectangle, any table within DIR_MAX: the 42 wedge edge products do not overflow and the distances stay in VFH_DIST.
FUNCTION = obstacle_outside
USES = iq_mag cross dot
INCLUDED_SOURCES = vfh.c
UNWIND = 10
LOOP_CONTRACTS = 1
include ../../Makefile.common

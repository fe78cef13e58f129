# obstacle_inside (vfh.c, static): the robot inside one obstacle's disc: the 20 dot products do not overflow and the distances stay in VFH_DIST.
FUNCTION = obstacle_inside
USES = dot
INCLUDED_SOURCES = vfh.c
UNWIND = 10
LOOP_CONTRACTS = 1
include ../../Makefile.common

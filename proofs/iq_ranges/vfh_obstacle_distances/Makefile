# obstacle_distances (vfh.c, static): all obstacles, the loop by its invariant: distances in VFH_DIST, inside and ignored within the obstacle mask and disjoint.
FUNCTION = obstacle_distances
USES = obstacle_outside obstacle_inside
INCLUDED_SOURCES = vfh.c
UNWIND = 41
LOOP_CONTRACTS = 1
include ../../Makefile.common

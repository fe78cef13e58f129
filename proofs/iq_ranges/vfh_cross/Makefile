# cross (vfh.c, static): e x w for a table entry within DIR_MAX and a displacement on the pose rectangle, without overflow.
FUNCTION = cross
INCLUDED_SOURCES = vfh.c
include ../../Makefile.common

# dot (vfh.c, static): e . w for a table entry within DIR_MAX and a displacement on the pose rectangle, without overflow.
FUNCTION = dot
INCLUDED_SOURCES = vfh.c
include ../../Makefile.common

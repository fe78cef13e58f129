/* fake stddef.h for the binding extractor: cffi knows the standard types */
#define NULL ((void *)0)

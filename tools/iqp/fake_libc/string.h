/* fake string.h for the binding extractor: cffi knows the standard types */

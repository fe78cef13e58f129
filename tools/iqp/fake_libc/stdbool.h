/* fake stdbool.h for the binding extractor: cffi knows the standard types */
#define true 1
#define false 0
#define bool _Bool

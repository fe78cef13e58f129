/* fake stdint.h for the binding extractor: cffi knows the standard types */
#define INT32_MAX 2147483647
#define INT32_MIN (-2147483647-1)
#define INT64_C(c) c ## LL
#define UINT32_MAX 4294967295U
#define INT16_MAX 32767
#define INT16_MIN (-32768)
#define UINT16_MAX 65535
#define INT64_MAX 9223372036854775807LL
#define INT64_MIN (-9223372036854775807LL-1)
#define UINT8_MAX 255

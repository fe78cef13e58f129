/*
 * stdint.h for the proofs.  goto-cc preprocesses with the host's gcc, whose <stdint.h> makes
 * int32_t an `int`; under CBMC's --LP32 data model (the C28x's 16-bit int and 32-bit long)
 * that would silently turn every int32_t into 16 bits.  This header picks the exact-width
 * types from the data model the proof runs in (-DIQP_LP32), so the firmware's int32_t is 32
 * bits in both models and only `int` changes width.
 */
#ifndef IQP_PROOF_STDINT_H
#define IQP_PROOF_STDINT_H

typedef signed char int8_t;
typedef unsigned char uint8_t;
typedef short int16_t;
typedef unsigned short uint16_t;
#ifdef IQP_LP32
typedef long int32_t;
typedef unsigned long uint32_t;
#define INT32_C(c) c##L
#define UINT32_C(c) c##UL
#else
typedef int int32_t;
typedef unsigned int uint32_t;
#define INT32_C(c) c
#define UINT32_C(c) c##U
#endif
typedef long long int64_t;
typedef unsigned long long uint64_t;
typedef int32_t intptr_t;
typedef uint32_t uintptr_t;
#define INT64_C(c) c##LL
#define UINT64_C(c) c##ULL

#define INT8_MIN (-128)
#define INT8_MAX 127
#define UINT8_MAX 255
#define INT16_MIN (-32767 - 1)
#define INT16_MAX 32767
#define UINT16_MAX 65535
#define INT32_MIN (-INT32_C(2147483647) - 1)
#define INT32_MAX INT32_C(2147483647)
#define UINT32_MAX UINT32_C(4294967295)
#define INT64_MIN (-INT64_C(9223372036854775807) - 1)
#define INT64_MAX INT64_C(9223372036854775807)
#define UINT64_MAX UINT64_C(18446744073709551615)

#endif /* IQP_PROOF_STDINT_H */

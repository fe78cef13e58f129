/* iq_sincos_q at Q_ANGLE: the contract, with the format a constant (see proofs/README.md, "The IQ
 * primitives' formats"). */
#include "IQmathLib.h"

void harness(void);

void harness(void)
{
    int32_t a;
    int32_t *s, *c;
    iq_sincos_q(a, Q_ANGLE, Q_TRIG, s, c);
}

/* iq_div at Q_TRIG: the contract, with the format a constant (see proofs/README.md, "The IQ
 * primitives' formats"). */
#include "IQmathLib.h"

void harness(void);

void harness(void)
{
    int32_t a, b;
    iq_div(a, b, Q_TRIG);
}

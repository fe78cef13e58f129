/* iq_atan2 at Q_ANGLE: the contract, with the format a constant (see proofs/README.md, "The IQ
 * primitives' formats"). */
#include "IQmathLib.h"

void harness(void);

void harness(void)
{
    int32_t y, x;
    iq_atan2(y, x, Q_ANGLE);
}

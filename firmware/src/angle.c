/* angle.c - heading normalisation and the innovation wrap (10.4); see angle.h. */
#include "angle.h"

#include "IQmathLib.h"
#include "fxp.h"

/* t mod ANGLE_TURN in [0, ANGLE_TURN), computed in 64 bits: C99's % truncates towards
 * zero, so a negative remainder is moved up by one turn. */
static int64_t mod_turn(int64_t t)
{
    int64_t r = t % ANGLE_TURN;
    return r < 0 ? r + ANGLE_TURN : r;
}

angle_t angle_normalize(int32_t theta)
{
    /* The result is below ANGLE_TURN; it fits angle_t only if the turn does (it does not
     * for degrees in IQ24: the proof of the degree build fails here, as it should). */
    return iq_narrow(mod_turn(theta));
}

angle_t angle_add(int32_t theta, int32_t delta)
{
    return iq_narrow(mod_turn((int64_t)theta + (int64_t)delta));
}

int32_t angle_diff(int32_t z, int32_t theta)
{
    int64_t d = mod_turn((int64_t)z - (int64_t)theta);
    return iq_narrow(d >= ANGLE_HALF ? d - ANGLE_TURN : d);
}

angle_t angle_from_decideg(uint16_t raw)
{
    /* raw <= 3599 and K_RAD_PER_DECIDEG < 2^(Q_ANGLE+32) * 0.0018: the product is below
     * 2^62 for every Q_ANGLE <= 30. */
    int64_t v = fx_round_shift64((int64_t)raw * K_RAD_PER_DECIDEG, 32);
    return iq_narrow(v);
}

int32_t angle_to_rad(angle_t theta)
{
#if ANGLE_UNIT_DEG
    return iq_rmpy(theta, K_DEG_TO_RAD, 30);
#else
    return theta;
#endif
}

void angle_sincos(angle_t theta, int32_t *s, int32_t *c)
{
    iq_sincos_q(angle_to_rad(theta), Q_ANGLE, Q_TRIG, s, c);
}

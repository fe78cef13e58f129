/* odometry.c - wheel odometry (3.2.1, 3.1, 3.2, 9.1); conventions in odometry.h. */
#include "odometry.h"

#include "IQmathLib.h"
#include "fxp.h"

void odo_enc_init(odo_enc_t *e)
{
    e->last_l = 0;
    e->last_r = 0;
    e->primed = 0;
    e->bad_run = 0;
}

/* now - last modulo 2^16 as a signed change in [-32768, 32767].  Written so that it is the
 * same with a 16-bit int (where uint16_t promotes to unsigned int) and a 32-bit int. */
static int32_t counter_change(uint16_t now, uint16_t last)
{
    uint16_t d = (uint16_t)(now - last);
    return d >= 0x8000u ? (int32_t)d - INT32_C(65536) : (int32_t)d;
}

int odo_encoder_delta(odo_enc_t *e, uint16_t raw_l, uint16_t raw_r, int16_t *dn_l, int16_t *dn_r)
{
    int32_t cl = counter_change(raw_l, e->last_l);
    int32_t cr = counter_change(raw_r, e->last_r);
    *dn_l = 0;
    *dn_r = 0;
    if (!e->primed) {
        /* The first reading only sets the reference. */
        e->last_l = raw_l;
        e->last_r = raw_r;
        e->primed = 1;
        return ODO_OK;
    }
    if (IN_RANGE(ENC_DELTA, cl) && IN_RANGE(ENC_DELTA, cr)) {
        e->last_l = raw_l;
        e->last_r = raw_r;
        e->bad_run = 0;
        *dn_l = (int16_t)cl;
        *dn_r = (int16_t)cr;
        return ODO_OK;
    }
    /* A jump no wheel can make in 1 ms: a glitch, or counts lost while the loop stalled.
     * Keep the reference for a few ticks (a glitch goes away), then take the new reading
     * as the reference and report that the motion in between is unknown. */
    if (e->bad_run + 1 < K_ENC_RESYNC_TICKS) {
        e->bad_run = (uint8_t)(e->bad_run + 1);
        return ODO_REJECT_JUMP;
    }
    e->last_l = raw_l;
    e->last_r = raw_r;
    e->bad_run = 0;
    return ODO_RESYNC;
}

int32_t odo_wheel_distance(int16_t dn, int wheel)
{
    /* |dn| <= 2^8 and K_M_PER_PULSE_* < 2^(Q_POS+16): the product is below 2^(Q_POS+24). */
    int64_t k = wheel == 0 ? ODO_M_PER_PULSE_L : ODO_M_PER_PULSE_R;
    return iq_narrow(fx_round_shift64((int64_t)dn * k, 32));
}

/* (d_r - d_l) / a, in Q_ANGLE (3.2.1, with the sign convention of odometry.h). */
static angle_t heading_change(int32_t dl_m, int32_t dr_m)
{
    /* |d_r - d_l| < 2^(Q_POS-6) and DTHETA_PER_M < 2^(Q_ANGLE+4): product < 2^58. */
    return iq_narrow(fx_round_shift64(((int64_t)dr_m - dl_m) * ODO_DTHETA_PER_M, Q_POS));
}

static void common_part(int32_t dl_m, int32_t dr_m, odo_delta_t *out)
{
    out->dl_m = dl_m;
    out->dr_m = dr_m;
    out->dtheta = heading_change(dl_m, dr_m);
    out->ds_m = fx_abs(dl_m) + fx_abs(dr_m);
}

/* d = (d_l + d_r) / 2, rounded. */
static int32_t centre_distance(int32_t dl_m, int32_t dr_m)
{
    return iq_narrow(fx_round_shift64((int64_t)dl_m + dr_m, 1));
}

void odo_step_segment(int32_t dl_m, int32_t dr_m, odo_delta_t *out)
{
    int32_t s, c, d = centre_distance(dl_m, dr_m);
    common_part(dl_m, dr_m, out);
    /* (3.2): turn by dtheta, then drive d: forward d cos(dtheta), left d sin(dtheta). */
    angle_sincos(out->dtheta, &s, &c);
    out->dy_m = fx_mul(d, Q_POS, c, Q_TRIG, Q_POS);
    out->dx_m = fx_mul(d, Q_POS, s, Q_TRIG, Q_POS);
}

void odo_step_arc(int32_t dl_m, int32_t dr_m, odo_delta_t *out)
{
    int32_t d = centre_distance(dl_m, dr_m);
    int32_t u, u2, sinc, vers;
    common_part(dl_m, dr_m, out);
    /* (3.1): the centre moves on an arc of radius r = d/u through the angle u:
     *   forward r sin u = d (1 - u^2/6 + u^4/120),
     *   left    r (1 - cos u) = d (u/2 - u^3/24 + u^5/720).
     * For |u| <= 0.12 rad the first omitted terms are below 6e-10 of d. */
    u = fx_convert(angle_to_rad(out->dtheta), Q_ANGLE, Q_TRIG);
    u2 = fx_mul(u, Q_TRIG, u, Q_TRIG, Q_TRIG);
    sinc = IQ_ONE(Q_TRIG) - fx_mul(u2, Q_TRIG, IQ_ONE(Q_TRIG) / 6 - fx_mul(u2, Q_TRIG, IQ_ONE(Q_TRIG) / 120, Q_TRIG, Q_TRIG), Q_TRIG, Q_TRIG);
    vers = fx_mul(u, Q_TRIG, IQ_ONE(Q_TRIG) / 2 - fx_mul(u2, Q_TRIG, IQ_ONE(Q_TRIG) / 24 - fx_mul(u2, Q_TRIG, IQ_ONE(Q_TRIG) / 720, Q_TRIG, Q_TRIG), Q_TRIG, Q_TRIG), Q_TRIG, Q_TRIG);
    out->dy_m = fx_mul(d, Q_POS, sinc, Q_TRIG, Q_POS);
    out->dx_m = fx_mul(d, Q_POS, vers, Q_TRIG, Q_POS);
}

void odo_step(int32_t dl_m, int32_t dr_m, odo_delta_t *out)
{
#if ODO_MODEL_ARC
    odo_step_arc(dl_m, dr_m, out);
#else
    odo_step_segment(dl_m, dr_m, out);
#endif
}

int odo_update(odo_enc_t *e, uint16_t raw_l, uint16_t raw_r, odo_delta_t *out)
{
    int rc = odo_encoder_delta(e, raw_l, raw_r, &out->dn_l, &out->dn_r);
    odo_step(odo_wheel_distance(out->dn_l, 0), odo_wheel_distance(out->dn_r, 1), out);
    return rc;
}

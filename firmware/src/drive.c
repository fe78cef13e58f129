/* drive.c - speed law (11.3), delta-angle mode (7.2.8), ramp (2.14), turn-drive-turn (5.4,
 * 11.2); see drive.h. */
#include "drive.h"

#include "IQmathLib.h"
#include "angle.h"
#include "fxp.h"

int32_t drive_speed_law(int32_t s_m)
{
    /* (11.3) v(s) = sqrt(2 a s): 2 a s in (m/s)^2, Q_SPEED. */
    int32_t v2 = fx_mul(K_A_MAX, Q_SPEED - 1, s_m, Q_POS, Q_SPEED);
    return fx_min(iq_sqrt(v2, Q_SPEED), K_V_WHEEL_MAX);
}

void drive_delta_angle(int32_t v_mps, int32_t dpsi_rad, int32_t *vl_mps, int32_t *vr_mps)
{
    /* omega = k dpsi (a proportional heading controller), at most the turn rate both wheels
     * can give; half = omega a / 2 is then at most v_max (2.4). */
    int32_t omega = fx_mul_sat(K_K_HEADING, Q_SPEED, dpsi_rad, Q_ANGLE, Q_SPEED, K_OMEGA_MAX);
    int32_t half = fx_mul(omega, Q_SPEED, K_WHEEL_BASE_CAL, Q_POS + 1, Q_SPEED);
    int32_t room = K_V_WHEEL_MAX - fx_abs(half);
    /* Keep the turn, give up forward speed: |v| + |half| <= v_max. */
    int32_t v = fx_clamp(v_mps, -room, room);
    *vl_mps = fx_clamp(v - half, -K_V_WHEEL_MAX, K_V_WHEEL_MAX);
    *vr_mps = fx_clamp(v + half, -K_V_WHEEL_MAX, K_V_WHEEL_MAX);
}

int32_t drive_ramp(int32_t current_mps, int32_t target_mps)
{
    return fx_clamp(target_mps, current_mps - K_DV_MAX_PER_TICK, current_mps + K_DV_MAX_PER_TICK);
}

void tdt_start(tdt_t *t, int32_t goal_x_m, int32_t goal_y_m, int32_t goal_theta_rad, int avoid)
{
    t->phase = TDT_TURN;
    t->avoid = avoid ? 1u : 0u;
    t->arrived = 0;
    t->goal_x_m = goal_x_m;
    t->goal_y_m = goal_y_m;
    t->goal_theta_rad = goal_theta_rad;
}

/* A heading error is small enough to end a turn phase. */
static int aligned(int32_t dpsi_rad)
{
    return fx_abs(dpsi_rad) <= K_GOAL_TOL_ANGLE;
}

void tdt_step(tdt_t *t, const tdt_input_t *in, int32_t *v_mps, int32_t *dpsi_rad)
{
    *v_mps = 0;
    *dpsi_rad = 0;
    if ((t->phase == TDT_TURN || t->phase == TDT_DRIVE) && in->goal_dist_m <= K_GOAL_TOL_POS) {
        t->phase = TDT_ALIGN; /* at the target with speed 0 (11.3) */
    }
    switch (t->phase) {
    case TDT_TURN: /* in place, towards the target (delta-angle command with speed 0) */
        *dpsi_rad = rad_diff(in->goal_bearing_rad, in->heading_rad);
        if (aligned(*dpsi_rad)) {
            t->phase = TDT_DRIVE;
        }
        break;
    case TDT_DRIVE:
        if (in->blocked) {
            break; /* no free sector: wait (the caller's VFH re-evaluates every tick) */
        }
        *dpsi_rad = rad_diff(in->steer_rad, in->heading_rad);
        if (fx_abs(*dpsi_rad) <= K_DRIVE_ALIGN_TOL) {
            /* (11.3) with s = min(goal distance, free distance in the chosen direction) */
            *v_mps = drive_speed_law(fx_min(in->goal_dist_m, in->free_dist_m));
        }
        break;
    case TDT_ALIGN: /* turn to the target orientation, then raise the flag */
        *dpsi_rad = rad_diff(t->goal_theta_rad, in->heading_rad);
        if (aligned(*dpsi_rad)) {
            t->phase = TDT_DONE;
            t->arrived = 1;
            *dpsi_rad = 0;
        }
        break;
    default: /* TDT_IDLE, TDT_DONE: stand still */
        break;
    }
}

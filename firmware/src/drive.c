/* drive.c - speed law (11.3), delta-angle mode (7.2.8), ramp (2.14), turn-drive-turn (5.4,
 * 11.2); see drive.h. */
#include "drive.h"

#include "IQmathLib.h"
#include "angle.h"
#include "fxp.h"
#include "observe.h"

int32_t drive_speed_law(int32_t s_m)
{
    /* (11.3) v(s) = sqrt(2 a s): 2 a s in (m/s)^2, Q_SPEED. */
    int32_t v2 = fx_mul(K_A_MAX, Q_SPEED - 1, s_m, Q_POS, Q_SPEED);
    OBSERVE("drive_speed_law", "v2", v2);
    return fx_min(iq_sqrt(v2, Q_SPEED), K_V_WHEEL_MAX);
}

void drive_delta_angle(int32_t v_mps, int32_t dpsi_rad, int32_t *vl_mps, int32_t *vr_mps)
{
    /* The turn is applied "as fast as possible" (7.2.8) and still stops at the target
     * heading: each wheel's speed u = omega a / 2 is the least of
     *   k |dpsi| a / 2            a proportional controller near the target,
     *   sqrt(a_max a |dpsi|)      the speed law (11.3) for the wheels' arc |dpsi| a / 2,
     *   v_max                     the wheel speed limit (2.12),
     * so that a wheel braking at a_max (2.14) stops the turn at the target. */
    int32_t mag = fx_abs(dpsi_rad);
    int32_t lin = fx_mul(fx_mul(K_K_HEADING, Q_SPEED, mag, Q_ANGLE, Q_SPEED), Q_SPEED,
                         K_WHEEL_BASE_CAL, Q_POS + 1, Q_SPEED);
    int32_t u2 = fx_mul(fx_mul(K_A_MAX, Q_SPEED, K_WHEEL_BASE_CAL, Q_POS, Q_SPEED), Q_SPEED, mag,
                        Q_ANGLE, Q_SPEED);
    int32_t half = fx_min(fx_min(lin, iq_sqrt(u2, Q_SPEED)), K_V_WHEEL_MAX);
    int32_t room, v;
    OBSERVE("drive_delta_angle", "half", half);
    if (dpsi_rad < 0) {
        half = -half;
    }
    OBSERVE("drive_delta_angle", "half", half);
    /* Keep the turn, give up forward speed: |v| + |half| <= v_max. */
    room = K_V_WHEEL_MAX - fx_abs(half);
    v = fx_clamp(v_mps, -room, room);
    *vl_mps = v - half;
    *vr_mps = v + half;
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
    if (t->phase == TDT_DRIVE && in->goal_dist_m <= K_GOAL_CAPTURE &&
        fx_abs(rad_diff(in->goal_bearing_rad, in->heading_rad)) > (int32_t)(RAD_HALF / 2)) {
        t->phase = TDT_ALIGN; /* passed the target: stop here instead of circling back */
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
        if (fx_abs(*dpsi_rad) < K_DRIVE_ALIGN_TOL) {
            /* (11.3) with s = min(goal distance, free distance in the chosen direction),
             * tapered linearly to 0 at a heading error of K_DRIVE_ALIGN_TOL: the robot
             * aligns first, then accelerates (11.2), without switching the speed on and off. */
            int32_t v = drive_speed_law(fx_min(in->goal_dist_m, in->free_dist_m));
            /* in [0, 1]; the clamp states that for the proofs (iq_div's contract has no
             * upper bound) and never acts */
            int32_t taper = fx_min(iq_div(K_DRIVE_ALIGN_TOL - fx_abs(*dpsi_rad), K_DRIVE_ALIGN_TOL, Q_TRIG),
                                   IQ_ONE(Q_TRIG));
            *v_mps = fx_mul(v, Q_SPEED, taper, Q_TRIG, Q_SPEED);
        }
        break;
    case TDT_ALIGN: /* stop, turn to the target orientation, then raise the flag */
        if (fx_abs(in->speed_mps) > K_DV_MAX_PER_TICK) {
            break; /* still braking from the drive: turning now would drive a curve */
        }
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

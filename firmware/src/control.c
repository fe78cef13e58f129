/* control.c - the 1 ms control tick (7.2.1); see control.h. */
#include "control.h"

#include "IQmathLib.h"
#include "angle.h"
#include "drive.h"
#include "fxp.h"

void fw_init(fw_t *fw, const pose_t *start, int32_t var_pos, int32_t var_theta)
{
    uint_least8_t i;
    odo_enc_init(&fw->enc);
    ekf_init(&fw->ekf, start, var_pos, var_theta);
    lat_init(&fw->lat);
    coll_init(&fw->coll);
    radio_rx_init(&fw->rx);
    radio_stats_init(&fw->radio);
    for (i = 0; i < K_OBSTACLE_MAX; i++) {
        fw->obs.pos[i].x_m = 0;
        fw->obs.pos[i].y_m = 0;
    }
    fw->obs.valid = 0;
    bhv_init(&fw->bhv);
    /* The compass only when the sensor-use command asks for it (cmd 9): the thesis's HMC6352
     * readings "hatten keinen Bezug zur Ausrichtung" (9) (docs/decisions.md). */
    fw->use_compass = 0;
    fw->use_accel = fw->use_global_vision = fw->use_local_vision = 1;
    fw->vl_mps = fw->vr_mps = 0;
    fw->tick = 0;
    for (i = 0; i < FW_REASON_COUNT; i++) {
        fw->counts.count[i] = 0;
    }
}

static void count(fw_t *fw, int reason)
{
    if (fw->counts.count[reason] < UINT32_MAX) {
        fw->counts.count[reason]++;
    }
}

/* A validated command that is not a motion command: world model and sensor use. */
static void world_command(fw_t *fw, const radio_cmd_t *cmd, fw_gv_fix_t *gv)
{
    pose_t z;
    switch (cmd->cmd) {
    case RADIO_CMD_VISION_POSE:
        if (!fw->use_global_vision) {
            count(fw, FW_REASON_GV_IGNORED);
        } else if (sensor_pose(cmd->x_mm, cmd->y_mm, cmd->theta_decideg, &z) == SENSOR_OK) {
            gv->have = 1;
            gv->z = z;
            REACHED(fw_radio_byte, "a global-vision pose accepted");
        }
        break;
    case RADIO_CMD_VISION_OBSTACLE:
        fw->obs.pos[cmd->number].x_m = sensor_mm_to_m(cmd->x_mm);
        fw->obs.pos[cmd->number].y_m = sensor_mm_to_m(cmd->y_mm);
        fw->obs.valid |= (uint32_t)1 << cmd->number;
        REACHED(fw_radio_byte, "an obstacle stored");
        break;
    case RADIO_CMD_SENSOR_USE:
        fw->use_compass = cmd->use_compass;
        fw->use_accel = cmd->use_accel;
        fw->use_global_vision = cmd->use_global_vision;
        fw->use_local_vision = cmd->use_local_vision;
        break;
    default:
        break;
    }
}

/* One radio byte: a command completed by it acts at once. */
int fw_radio_byte(fw_t *fw, uint_least8_t raw, fw_gv_fix_t *gv, uint_least8_t *which)
{
    radio_cmd_t cmd = {0};
    int r = radio_receive(&fw->rx, &fw->radio, raw, &cmd);
    *which = 255;
    if (r == RADIO_OK) {
        *which = cmd.cmd;
        world_command(fw, &cmd, gv);
        (void)bhv_command(&fw->bhv, &cmd, fw->ekf.x.x_m, fw->ekf.x.y_m, angle_to_rad(fw->ekf.x.theta));
        REACHED(fw_radio_byte, "a command completed");
    }
    return r;
}

/* The radio bytes of this tick: commands act at once, in order. */
void fw_sense_radio(fw_t *fw, const fw_inputs_t *in, fw_gv_fix_t *gv, fw_radio_log_t *log)
{
    uint_least8_t i, n = in->radio_n;
    if (n > FW_RADIO_BYTES_MAX) {
        count(fw, FW_REASON_RADIO_OVERRUN);
        n = FW_RADIO_BYTES_MAX;
    }
    /* The proof of this function takes the loop by its invariant (one inductive step instead
     * of eight unrolled calls: proofs/iq_ranges/fw_sense_radio). */
    for (i = 0; i < FW_RADIO_BYTES_MAX; i++)
        LOOP_ASSIGNS(i, FW_RADIO_WRITES(fw), *gv, *log)
        LOOP_INVARIANT(i <= FW_RADIO_BYTES_MAX && n <= FW_RADIO_BYTES_MAX && FW_RADIO_OK(fw) && FW_GV_OK(gv))
        LOOP_DECREASES(FW_RADIO_BYTES_MAX - i)
    {
        int r = RADIO_NONE;
        uint_least8_t which = 255;
        if (i < n) {
            r = fw_radio_byte(fw, in->radio[i], gv, &which);
            REACHED(fw_sense_radio, "a byte read");
        }
        log->result[i] = (int_least8_t)r;
        log->cmd[i] = which;
    }
}

/* Odometry and collision detection. */
int fw_sense_motion(fw_t *fw, const fw_inputs_t *in, odo_delta_t *d, fw_trace_t *trace)
{
    int collision = 0;
    int rc = odo_update(&fw->enc, in->enc_l, in->enc_r, d);
    if (rc == ODO_REJECT_JUMP) {
        count(fw, FW_REASON_ODO_JUMP);
    } else if (rc == ODO_RESYNC) {
        count(fw, FW_REASON_ODO_RESYNC);
        collision = 1; /* the motion in between is unknown: as after a collision (10.19) */
    }
    if (fw->use_accel && in->accel_new) {
        uint32_t rejected = fw->coll.rejected;
        collision |= coll_update(&fw->coll, in->accel[0], in->accel[1]);
        if (fw->coll.rejected != rejected) {
            count(fw, FW_REASON_ACCEL_RANGE);
        }
    }
    if (trace) {
        trace->odo_rc = (int_least8_t)rc;
        trace->collision = (uint_least8_t)collision;
    }
    return collision;
}

/* The corrections of this tick (Table 10.1), each fix moved to now (10.6). */
void fw_correct(fw_t *fw, const fw_inputs_t *in, const fw_gv_fix_t *gv, fw_trace_t *trace)
{
    angle_t zc;
    pose_t z, zn;
    int32_t rx[3];
    uint32_t win[2];
    uint32_t reloc = fw->ekf.stats.relocalisations;
    uint32_t reloc_th = fw->ekf.stats.heading_relocalisations;
    uint32_t reloc_pos = fw->ekf.stats.position_relocalisations;
    if (fw->use_compass && in->compass_new) {
        if (sensor_compass(in->compass_decideg, &zc) == SENSOR_OK) {
            int g = ekf_correct_compass(&fw->ekf, zc, 0); /* latency K_LAT_COMPASS_MS = 0 */
            if (trace) {
                trace->fix_compass = 1;
                trace->z_compass = zc;
                trace->gated_compass = g == EKF_REJECT_GATE ? 4u : 0u;
            }
            REACHED(fw_correct, "a compass fix used");
        } else {
            count(fw, FW_REASON_COMPASS_RANGE);
        }
    }
    if (trace) {
        trace->x_compass = fw->ekf.x;
        trace->p_compass = fw->ekf.p;
    }
    if (fw->use_local_vision && in->lv_new) {
        int rc = sensor_pose(in->lv_x_mm, in->lv_y_mm, in->lv_theta_decideg, &z);
        if (rc == SENSOR_OK) {
            lat_compensate(&fw->lat, K_LAT_LV_MS, K_LAT_LV_JITTER_MS, &z, &zn, rx, win);
            int mask = ekf_correct_pose(&fw->ekf, EKF_SENSOR_LOCAL_VISION, &zn, rx, win);
            if (trace) {
                trace->fix_lv = 1;
                trace->z_lv = zn;
                trace->r_lv[0] = rx[0];
                trace->r_lv[1] = rx[1];
                trace->r_lv[2] = rx[2];
                trace->gated_lv = (uint_least8_t)mask;
            }
            REACHED(fw_correct, "a local-vision fix used");
        } else {
            count(fw, rc == SENSOR_REJECT_RANGE ? FW_REASON_LV_RANGE : FW_REASON_LV_OFF_FIELD);
        }
    }
    if (trace) {
        trace->x_lv = fw->ekf.x;
        trace->p_lv = fw->ekf.p;
        trace->th_gated_run_lv = fw->ekf.th_gated_run;
        trace->pos_gated_run_lv = fw->ekf.pos_gated_run;
    }
    if (gv->have) {
        lat_compensate(&fw->lat, K_LAT_GV_MS, K_LAT_GV_JITTER_MS, &gv->z, &zn, rx, win);
        int mask = ekf_correct_pose(&fw->ekf, EKF_SENSOR_GLOBAL_VISION, &zn, rx, win);
        if (trace) {
            trace->fix_gv = 1;
            trace->z_gv = zn;
            trace->r_gv[0] = rx[0];
            trace->r_gv[1] = rx[1];
            trace->r_gv[2] = rx[2];
            trace->gated_gv = (uint_least8_t)mask;
        }
        REACHED(fw_correct, "a global-vision fix used");
    }
    if (trace) {
        trace->relocalised = fw->ekf.stats.relocalisations != reloc;
        trace->heading_relocalised = fw->ekf.stats.heading_relocalisations != reloc_th;
        trace->position_relocalised = fw->ekf.stats.position_relocalisations != reloc_pos;
    }
}

/* What the planner needs: distance and bearing of the target, and the direction to drive
 * in (VFH+ when collision avoidance is on, else straight at the target). */
void fw_plan(const fw_t *fw, tdt_input_t *p, fw_trace_t *trace)
{
    int32_t gx, gy;
    uint_least8_t avoid;
    int has = bhv_goal(&fw->bhv, &gx, &gy, &avoid);
    p->heading_rad = angle_to_rad(fw->ekf.x.theta);
    p->goal_dist_m = p->goal_bearing_rad = p->steer_rad = p->free_dist_m = 0;
    p->blocked = 0;
    p->speed_mps = iq_narrow(fx_round_shift64((int64_t)fw->vl_mps + fw->vr_mps, 1));
    if (has && avoid) {
        vfh_result_t v;
        vec2_t goal = {gx, gy};
        vfh_evaluate(fw->ekf.x.x_m, fw->ekf.x.y_m, p->heading_rad, p->speed_mps, &goal, &fw->obs, &v);
        p->goal_dist_m = fx_min(v.goal_dist_m, PLAN_DIST_MAX);
        p->goal_bearing_rad = v.goal_bearing_rad;
        p->steer_rad = v.heading_rad;
        p->free_dist_m = fx_min(v.free_m, PLAN_DIST_MAX);
        p->blocked = v.chosen < 0;
        if (trace) {
            trace->vfh = v;
        }
    } else if (has) {
        int32_t dx = gx - fw->ekf.x.x_m, dy = gy - fw->ekf.x.y_m;
        p->goal_dist_m = fx_min(iq_mag(dx, dy), PLAN_DIST_MAX);
        p->goal_bearing_rad = iq_atan2(dy, dx, Q_ANGLE);
        p->steer_rad = p->goal_bearing_rad;
        p->free_dist_m = p->goal_dist_m;
    }
    if (trace) {
        trace->planned = (uint_least8_t)has;
        trace->avoid = (uint_least8_t)(has && avoid);
        trace->goal_x_m = gx;
        trace->goal_y_m = gy;
        trace->plan = *p;
    }
}

/* Rounding can leave P with a negative 2x2 principal minor (cov.h, COV_MINOR_OK): restored
 * after the prediction and after the corrections, so that every P the next stage reads has
 * them >= 0 (the premise of the gain clamp's K_MAX, ekf.h). */
static void guard_minors(fw_t *fw)
{
    fw->ekf.stats.guarded_minors += (uint32_t)cov_guard_minors(&fw->ekf.p);
}

/* The tick; trace == NULL in the proven, production path (fw_tick). */
static void tick(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out, fw_trace_t *trace)
{
    odo_delta_t d;
    pose_t motion;
    fw_gv_fix_t gv = {0};
    fw_radio_log_t radio_log;
    int i;
    tdt_input_t p;
    bhv_output_t bo;
    int32_t target_l_mps, target_r_mps;
    uint32_t flushes = fw->ekf.stats.noise_flushes, propagations = fw->ekf.stats.propagations;
    if (trace) {
        fw_trace_t zero = {0};
        *trace = zero;
        trace->tick = fw->tick;
    }
    /* sensing */
    fw_sense_radio(fw, in, &gv, &radio_log);
    if (trace) {
        for (i = 0; i < FW_RADIO_BYTES_MAX; i++) {
            trace->radio_result[i] = radio_log.result[i];
            trace->radio_cmd[i] = radio_log.cmd[i];
        }
    }
    int collision = fw_sense_motion(fw, in, &d, trace);
    /* world model */
    ekf_predict(&fw->ekf, &d, collision, &motion);
    guard_minors(fw);
    lat_push(&fw->lat, &motion, (uint32_t)fx_abs(d.dn_l), (uint32_t)fx_abs(d.dn_r));
    if (trace) {
        trace->flushed = fw->ekf.stats.noise_flushes != flushes;
        trace->propagated = fw->ekf.stats.propagations != propagations;
        trace->motion = motion;
        trace->x_pred = fw->ekf.x;
        trace->p_pred = fw->ekf.p;
        trace->noise_pulses_l = fw->ekf.noise_pulses_l;
        trace->a13_sum = fw->ekf.a13_sum;
        trace->a23_sum = fw->ekf.a23_sum;
        trace->noise_pulses_r = fw->ekf.noise_pulses_r;
    }
    fw_correct(fw, in, &gv, trace);
    guard_minors(fw);
    /* planning */
    fw_plan(fw, &p, trace);
    bhv_step(&fw->bhv, &p, &bo);
    /* drive: delta-angle or wheel-speed mode (7.2.8), ramped (2.14) */
    if (bo.wheel_mode) {
        target_l_mps = bo.vl_mps;
        target_r_mps = bo.vr_mps;
        REACHED(fw_tick, "wheel-speed mode");
    } else {
        drive_delta_angle(bo.v_mps, bo.dpsi_rad, &target_l_mps, &target_r_mps);
        REACHED(fw_tick, "delta-angle mode");
    }
    fw->vl_mps = drive_ramp(fw->vl_mps, target_l_mps);
    fw->vr_mps = drive_ramp(fw->vr_mps, target_r_mps);
    out->vl_mps = fw->vl_mps;
    out->vr_mps = fw->vr_mps;
    out->arrived = (fw->bhv.mode == BHV_GOTO) && fw->bhv.tdt.arrived;
    fw->tick++;
    if (trace) {
        trace->odo = d;
        trace->bhv_mode = fw->bhv.mode;
        trace->tdt_phase = fw->bhv.tdt.phase;
        trace->bhv = bo;
        trace->target_l_mps = target_l_mps;
        trace->target_r_mps = target_r_mps;
        trace->x = fw->ekf.x;
        trace->p = fw->ekf.p;
        trace->gv_gated_run = fw->ekf.gv_gated_run;
        trace->th_gated_run = fw->ekf.th_gated_run;
        trace->pos_gated_run = fw->ekf.pos_gated_run;
        trace->out = *out;
    }
}

void fw_tick(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out)
{
    tick(fw, in, out, (fw_trace_t *)0);
}

void fw_tick_traced(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out, fw_trace_t *trace)
{
    tick(fw, in, out, trace);
}

void fw_run(fw_t *fw, const fw_inputs_t *in, fw_outputs_t *out, fw_trace_t *trace, uint32_t n)
{
    uint32_t k;
    for (k = 0; k < n; k++) {
        tick(fw, &in[k], &out[k], trace ? &trace[k] : (fw_trace_t *)0);
    }
}

void fw_step_hal(fw_t *fw)
{
    fw_inputs_t in;
    fw_outputs_t out;
    hal_read_inputs(&in);
    fw_tick(fw, &in, &out);
    hal_write_outputs(&out);
}

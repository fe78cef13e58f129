/*
 * behaviour.h - the actions a radio command starts (7.2.5.1, 7.2.6, 8.1, 9.1, 9.3.1).
 *
 *   stop (cmd 0)              stand still (wheel-speed mode, 0)
 *   wheel speeds (cmd 1)      the commanded wheel speeds (wheel-speed mode, 7.2.8)
 *   odometry run (cmd 2, 3)   one UMBmark loop (9.1): a 1 m square clockwise (2) or
 *                             counter-clockwise (3) from the current pose, then stop
 *   go to position (cmd 4)    turn-drive-turn to (x, y, theta), optionally with VFH+
 *   latency test (cmd 6)      turns in place to +-45 deg about the start heading, switching
 *                             every second, for the vision latency measurement (9.3.1)
 *   square drive (cmd 8)      drives the 1 m square counter-clockwise continuously (8.1)
 *
 * Commands 5 (vision pose), 7 (obstacle) and 9 (sensor use) feed the world model and are
 * handled by the control tick; they do not change the behaviour.
 * Square corners are clamped into the wall rectangle so that a square started near a wall
 * stays drivable (DECISION).
 */
#ifndef IQP_BEHAVIOUR_H
#define IQP_BEHAVIOUR_H

#include <stdint.h>

#include "contracts.h"
#include "drive.h"
#include "ekf.h"
#include "radio.h"
#include "ranges.h"

#define BHV_STOP 0
#define BHV_WHEELS 1
#define BHV_ODO_RUN 2
#define BHV_GOTO 3
#define BHV_SQUARE 4
#define BHV_LATENCY_TEST 5

typedef struct {
    uint_least8_t mode;
    uint_least8_t avoid;   /* collision avoidance for goto / square */
    uint_least8_t corner;  /* square and odometry run: the corner being driven to, 1..4; 0 before the first (bhv_init) */
    int_least8_t turn_dir; /* square: +1 counter-clockwise, -1 clockwise */
    int32_t origin_x_m, origin_y_m, origin_th_rad; /* square: start pose; latency test: centre */
    int32_t dir_c, dir_s;  /* square: cos, sin of the start heading (Q_TRIG) */
    int32_t wheel_l_mps, wheel_r_mps; /* wheel-speed mode targets (Q_SPEED) */
    uint32_t t_ms;   /* latency test: time since start */
    tdt_t tdt;
} bhv_t;

/* What the behaviour asks of the drive this tick. */
typedef struct {
    uint_least8_t wheel_mode;          /* 1: wheel speeds vl, vr; 0: delta-angle v, dpsi */
    int32_t vl_mps, vr_mps;      /* Q_SPEED */
    int32_t v_mps, dpsi_rad;     /* Q_SPEED, Q_ANGLE radians */
} bhv_output_t;

#define BHV_OK(b)                                                                           \
    ((b)->mode <= BHV_LATENCY_TEST && (b)->corner <= 4 &&                                   \
     ((b)->turn_dir == 1 || (b)->turn_dir == -1) &&                                         \
     IN_RANGE(VFH_WALL_X, (b)->origin_x_m) && IN_RANGE(VFH_WALL_Y, (b)->origin_y_m) &&      \
     0 <= (b)->origin_th_rad && (b)->origin_th_rad < RAD_TURN &&                            \
     IN_RANGE(TRIG, (b)->dir_c) && IN_RANGE(TRIG, (b)->dir_s) &&                            \
     IN_RANGE(VFH_WALL_X, (b)->tdt.goal_x_m) && IN_RANGE(VFH_WALL_Y, (b)->tdt.goal_y_m) &&  \
     0 <= (b)->tdt.goal_theta_rad && (b)->tdt.goal_theta_rad < RAD_TURN &&                  \
     IN_RANGE(WHEEL_SPEED, (b)->wheel_l_mps) && IN_RANGE(WHEEL_SPEED, (b)->wheel_r_mps))

void bhv_init(bhv_t *b)
    REQUIRES(VALID(b))
    ASSIGNS(*b)
    ENSURES(BHV_OK(b) && b->mode == BHV_STOP);

/* A validated motion command (0, 1, 2, 3, 4, 6, 8) from the estimated pose est (radians
 * heading); other commands leave the behaviour unchanged.  Returns 1 if it was one. */
int bhv_command(bhv_t *b, const radio_cmd_t *cmd, int32_t x_m, int32_t y_m, int32_t th_rad)
    REQUIRES(VALID(b) && VALID(cmd) && BHV_OK(b) && RADIO_COMMAND_OK(cmd))
    REQUIRES(IN_RANGE(POSE_X, x_m) && IN_RANGE(POSE_Y, y_m) && 0 <= th_rad && th_rad < RAD_TURN)
    ASSIGNS(*b)
    ENSURES(BHV_OK(b));

/* The target the planner should evaluate this tick (goto, square, odometry run). */
int bhv_goal(const bhv_t *b, int32_t *gx_m, int32_t *gy_m, uint_least8_t *avoid)
    REQUIRES(VALID(b) && VALID(gx_m) && VALID(gy_m) && VALID(avoid) && BHV_OK(b))
    ASSIGNS(*gx_m, *gy_m, *avoid)
    ENSURES(RESULT == 0 || RESULT == 1)
    ENSURES(IMPLIES(RESULT != 0, IN_RANGE(VFH_WALL_X, *gx_m) && IN_RANGE(VFH_WALL_Y, *gy_m)))
    ENSURES(IMPLIES(RESULT == 0, *gx_m == 0 && *gy_m == 0 && *avoid == 0));

/* One tick. */
void bhv_step(bhv_t *b, const tdt_input_t *plan, bhv_output_t *out)
    REQUIRES(VALID(b) && VALID(plan) && VALID(out) && BHV_OK(b))
    REQUIRES(IN_RANGE(PLAN_DIST, plan->goal_dist_m) && IN_RANGE(PLAN_DIST, plan->free_dist_m))
    ASSIGNS(*b, *out)
    ENSURES(BHV_OK(b))
    ENSURES(out->wheel_mode <= 1 && IN_RANGE(WHEEL_SPEED, out->vl_mps) &&
            IN_RANGE(WHEEL_SPEED, out->vr_mps))
    ENSURES(IN_RANGE(ROBOT_SPEED, out->v_mps) && IN_RANGE(INNOV_ANGLE_RAD, out->dpsi_rad));

#endif /* IQP_BEHAVIOUR_H */

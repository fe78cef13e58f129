/*
 * eva_latency.c - Eva's entry point for lat_compensate (10.6), the one function the tick
 * analysis (eva_tick.c) uses by its contract: run by run_framac.py as "frama-c/eva-latency".
 *
 * Why apart: lat_compensate finds the buffer entry `n` ticks back as head - n or, wrapped,
 * head + K_LAT_BUF_LEN - n (latency.c, back()).  The wrapped index is below K_LAT_BUF_LEN
 * only because head < n on that branch: a relation between two values that a non-relational
 * domain loses (with head and n both intervals the index looks like [1, 171]).  It is exact
 * when head is a single value, so this analysis partitions the states on the head index
 * (-eva-partition-value g_head: K_LAT_BUF_LEN analyses of one call each), which would cost
 * that factor on the whole tick.
 *
 * The buffer: LAT_OK (head < K_LAT_BUF_LEN, 1 <= fill <= K_LAT_BUF_LEN), every running sum
 * any uint32 (the sums wrap; their differences are clamped).  The fix: any validated pose
 * (on the field, heading normalised, lat_compensate's precondition).  The calls: the two the
 * tick makes, local vision (K_LAT_LV_MS +- K_LAT_LV_JITTER_MS) and global vision (K_LAT_GV_MS
 * +- K_LAT_GV_JITTER_MS).  Eva checks every alarm and lat_compensate's postconditions,
 * including the \initialized one that eva_specs.h adds for the tick analysis.
 */
#include "__fc_builtin.h"
#include "eva_specs.h"

lat_buf_t buf;
pose_t z, z_now;
int32_t r_extra[3];
uint32_t pulses[2];
uint16_t g_head;
int g_sensor; /* 0 local vision, 1 global vision: a partition, so each call keeps its own
                  (latency, jitter) pair */

int main(void)
{
    uint16_t latency, jitter;
    Frama_C_make_unknown((char *)&buf, sizeof buf);
    g_head = Frama_C_unsigned_short_interval(0, K_LAT_BUF_LEN - 1);
    buf.head = g_head;
    buf.fill = Frama_C_unsigned_short_interval(1, K_LAT_BUF_LEN);
    z.x_m = Frama_C_int_interval(0, K_FIELD_X);
    z.y_m = Frama_C_int_interval(0, K_FIELD_Y);
    z.theta = (angle_t)Frama_C_long_long_interval(0, ANGLE_TURN - 1);
    g_sensor = Frama_C_interval(0, 1);
    if (g_sensor == 0) {
        latency = K_LAT_LV_MS;
        jitter = K_LAT_LV_JITTER_MS;
    } else {
        latency = K_LAT_GV_MS;
        jitter = K_LAT_GV_JITTER_MS;
    }
    lat_compensate(&buf, latency, jitter, &z, &z_now, r_extra, pulses);
    Frama_C_show_each_lat_z_now_x_m(z_now.x_m);
    Frama_C_show_each_lat_z_now_y_m(z_now.y_m);
    Frama_C_show_each_lat_z_now_theta(z_now.theta);
    Frama_C_show_each_lat_r_extra_x(r_extra[0]);
    Frama_C_show_each_lat_r_extra_y(r_extra[1]);
    Frama_C_show_each_lat_r_extra_theta(r_extra[2]);
    Frama_C_show_each_lat_pulses_l(pulses[0]);
    Frama_C_show_each_lat_pulses_r(pulses[1]);
    return 0;
}

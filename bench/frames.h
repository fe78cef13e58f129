/*
 * frames.h - radio frames for the benchmark scenario (7.2.5.1 wire format, radio.h).
 * A stimulus only: bench_frames.c checks that the firmware's own receiver accepts every
 * frame it builds (bench_fail otherwise), so a wrong encoder cannot go unnoticed.
 */
#ifndef BENCH_FRAMES_H
#define BENCH_FRAMES_H

#include <stdint.h>

#define FRAME_RAW_BYTES 20 /* start byte + 9 packet bytes, two raw bytes each */

/* Command 5, global-vision pose: x, y in mm, heading in 0.1 deg. */
void frame_vision_pose(uint8_t raw[FRAME_RAW_BYTES], uint32_t x_mm, uint32_t y_mm, uint32_t th);
/* Command 7, obstacle number n at x, y mm. */
void frame_obstacle(uint8_t raw[FRAME_RAW_BYTES], uint32_t n, uint32_t x_mm, uint32_t y_mm);
/* Command 4, go to x, y mm, heading 0.1 deg, collision avoidance on/off. */
void frame_goto(uint8_t raw[FRAME_RAW_BYTES], uint32_t x_mm, uint32_t y_mm, uint32_t th, int avoid);

#endif

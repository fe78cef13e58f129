/* frames.c - see frames.h. */
#include "frames.h"

#include "ranges.h"

/* Field of `width` bits at packet bits first.. (bit 0 = MSB of byte 0), MSB first. */
static void put(uint8_t pkt[9], int first, int width, uint32_t v)
{
    int i;
    for (i = 0; i < width; i++) {
        if ((v >> (width - 1 - i)) & 1u) {
            int bit = first + i;
            pkt[bit / 8] |= (uint8_t)(1u << (7 - bit % 8));
        }
    }
}

/* One data nibble -> one raw byte: chip pairs (7,6) .. (1,0), "01" = 1, "10" = 0. */
static uint8_t manchester_nibble(uint8_t n)
{
    uint8_t raw = 0;
    int i;
    for (i = 0; i < 4; i++) {
        raw |= (uint8_t)(((n >> (3 - i)) & 1u) ? (1u << (6 - 2 * i)) : (1u << (7 - 2 * i)));
    }
    return raw;
}

static void finish(uint8_t raw[FRAME_RAW_BYTES], const uint8_t pkt[9])
{
    int i;
    raw[0] = manchester_nibble((uint8_t)(K_RADIO_START_BYTE >> 4));
    raw[1] = manchester_nibble((uint8_t)(K_RADIO_START_BYTE & 15));
    for (i = 0; i < 9; i++) {
        raw[2 + 2 * i] = manchester_nibble((uint8_t)(pkt[i] >> 4));
        raw[3 + 2 * i] = manchester_nibble((uint8_t)(pkt[i] & 15));
    }
}

void frame_vision_pose(uint8_t raw[FRAME_RAW_BYTES], uint32_t x_mm, uint32_t y_mm, uint32_t th)
{
    uint8_t pkt[9] = {0};
    put(pkt, 0, 8, 5);
    put(pkt, 8, 14, x_mm);
    put(pkt, 22, 14, y_mm);
    put(pkt, 36, 15, th);
    finish(raw, pkt);
}

void frame_obstacle(uint8_t raw[FRAME_RAW_BYTES], uint32_t n, uint32_t x_mm, uint32_t y_mm)
{
    uint8_t pkt[9] = {0};
    put(pkt, 0, 8, 7);
    put(pkt, 8, 16, n);
    put(pkt, 24, 16, x_mm);
    put(pkt, 40, 16, y_mm);
    finish(raw, pkt);
}

void frame_goto(uint8_t raw[FRAME_RAW_BYTES], uint32_t x_mm, uint32_t y_mm, uint32_t th, int avoid)
{
    uint8_t pkt[9] = {0};
    put(pkt, 0, 8, 4);
    put(pkt, 8, 16, x_mm);
    put(pkt, 24, 16, y_mm);
    put(pkt, 40, 15, th);
    put(pkt, 55, 1, avoid ? 1u : 0u);
    finish(raw, pkt);
}
